// core/analysis: transfer functions of the design against the closed forms of eq. (14), the
// MIMO eigenvalues of eq. (19)/(20), eq. (15)-(17), harmonic balance (eq. 16) and the Loeb
// criterion, the discrete and sampled loops, margins, the JSON and CSV outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "core/analysis/analysis.hpp"
#include "core/common/error.hpp"
#include "core/control/anti_windup.hpp"

namespace fa = fivebar::analysis;
using fivebar::AwMode;
using fivebar::AxisDesign;
using fivebar::cplx;
using fivebar::Discretization;
using fivebar::ParamSet;
using fivebar::Poly;
using fivebar::Tf;

namespace {

constexpr double kPi = std::numbers::pi;

double rel(cplx a, cplx b) {
  return std::abs(a - b) / std::abs(b);
}

std::vector<double> logspace(double a, double b, int n) {
  std::vector<double> w;
  for (int i = 0; i < n; ++i) w.push_back(a * std::pow(b / a, static_cast<double>(i) / (n - 1)));
  return w;
}

ParamSet withT2(double T2) {
  ParamSet p;
  p.anti_windup.T2 = T2;
  return p;
}

const fa::Verdict& verdict(const fa::AnalysisResult& r, AwMode mode, const std::string& view,
                           bool sampled = false) {
  for (const auto& v : r.verdicts)
    if (v.mode == mode && v.view == view && v.sampled == sampled) return v;
  throw std::runtime_error("no verdict " + name(mode) + "/" + view);
}

}  // namespace

// ---- eq. (13c), (14): the realization equals the closed forms --------------------------------

TEST(Design, RealizationsMatchEq14ClosedForms) {
  for (double D : {0.5, 1.0 / std::sqrt(2.0), 1.0})
    for (double T2f : {0.1, 0.25, 0.6, 0.95}) {
      const AxisDesign d(D, 1e-3, 7e-3, 7e-3 * T2f);
      const Tf zero = Tf::constant(0.0);
      for (double w : logspace(0.1, 1e5, 200)) {
        const cplx s(0, w);
        const auto ka = fivebar::glawcAt(s, d.Gp(), d.Kvel(), d.KA(), zero);  // K_D = 0
        const auto kd = fivebar::glawcAt(s, d.Gp(), d.Kvel(), zero, d.KD());  // K_A = 0
        EXPECT_LT(rel(ka.Lv, d.Lv()(s)), 1e-9) << "D " << D << " w " << w;
        EXPECT_LT(rel(ka.Hdelta, d.Hdelta()(s)), 1e-9) << "D " << D << " w " << w;
        EXPECT_LT(rel(ka.P, d.P()(s)), 1e-9);
        EXPECT_LT(rel(kd.Lv, d.Lv()(s)), 1e-9) << "D " << D << " w " << w;
        EXPECT_LT(rel(kd.Hdelta, d.Hdelta()(s)), 1e-9) << "D " << D << " w " << w;
      }
    }
}

TEST(Loop, ContinuousAwcsLoopIsEq14InBothRealizations) {
  for (double T2 : {0.5e-3, 1.75e-3, 5e-3}) {
    const ParamSet p = withT2(T2);
    const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, T2);
    for (const char* real : {"KA", "KD"}) {
      const fa::ModeLoop loop(p, AwMode::Awcs, false, real);
      for (double w : logspace(0.1, 1e5, 120)) {
        EXPECT_LT(rel(loop.L(w, fa::View::Velocity), d.Lv().atFrequency(w)), 1e-9)
            << real << " w " << w;
        EXPECT_LT(rel(loop.Hdelta(w), d.Hdelta().atFrequency(w)), 1e-9) << real << " w " << w;
        EXPECT_LT(rel(loop.P(w, fa::View::Velocity), d.P().atFrequency(w)), 1e-9);
      }
    }
  }
}

TEST(Loop, LinearAndFullViewForms) {
  const ParamSet p;
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  const fa::ModeLoop lin(p, AwMode::Linear, false), sat(p, AwMode::Saturated, false),
      aw(p, AwMode::Awcs, false);
  for (double w : logspace(0.5, 2e4, 80)) {
    const cplx s(0, w);
    const cplx KG = d.Kvel()(s) * d.Gp()(s), Kpos = d.Kpos()(s);
    // K_A = K_D = 0: L_v = -K_P G_P; full view L = -K_vel G_P (1 + K_pos/s).
    EXPECT_LT(rel(lin.L(w, fa::View::Velocity), -KG), 1e-12);
    EXPECT_LT(rel(lin.L(w, fa::View::Full), -KG * (1.0 + Kpos / s)), 1e-12);
    EXPECT_EQ(sat.L(w, fa::View::Full), lin.L(w, fa::View::Full));
    // With the anti-windup filter: L_full = L_v - P K_pos T_vel / s.
    const cplx Tvel = KG / (1.0 + KG);
    EXPECT_LT(rel(aw.L(w, fa::View::Full), d.Lv()(s) - d.P()(s) * Kpos * Tvel / s), 1e-9) << w;
  }
}

TEST(Loop, BackCalculationClosedForm) {
  ParamSet p;
  p.anti_windup.T_t = 3e-3;
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  const fa::ModeLoop bc(p, AwMode::Backcalc, false), vec(p, AwMode::Vector, false),
      cl(p, AwMode::Clamping, false);
  EXPECT_TRUE(bc.lti());
  EXPECT_FALSE(cl.lti());
  for (double w : logspace(1, 1e4, 50)) {
    const cplx s(0, w);
    const cplx Tts = p.anti_windup.T_t * s;
    const cplx expect = 1.0 - (1.0 + d.Kvel()(s) * d.Gp()(s)) * Tts / (Tts + 1.0);
    EXPECT_LT(rel(bc.L(w, fa::View::Velocity), expect), 1e-12);
    EXPECT_EQ(vec.L(w, fa::View::Velocity), bc.L(w, fa::View::Velocity));
    EXPECT_LT(rel(cl.L(w, fa::View::Velocity), -d.Kvel()(s) * d.Gp()(s)), 1e-12);
  }
}

// The controller's discrete back-calculation (TextbookLoop): u = a_ff + V1 e + I + h w with
// I <- I + Ts w, w = (V1/T_I) e + (v - u)/T_t, h = Ts/2 (Tustin) or Ts (backward Euler). So
// u = K_vel,d e + I_d (v - u)/T_t with I_d = h + Ts z^-1/(1 - z^-1), the integrator of the
// method: the sampled K_P K_A must be I_d/T_t and K_vel,d = V1 + (V1/T_I) I_d.
TEST(Loop, SampledBackCalculationMatchesTheControllerStructure) {
  for (const Discretization method : {Discretization::Tustin, Discretization::BackwardEuler}) {
    ParamSet p;
    p.controller.discretization = method;
    const double Ts = p.controller.Ts, h = method == Discretization::Tustin ? Ts / 2 : Ts;
    const fa::ModeLoop bc(p, AwMode::Backcalc, true);
    for (double w : {10.0, 800.0, 5000.0}) {
      const fa::LoopPoint q = bc.at(w);
      const cplx zi = 1.0 / std::polar(1.0, w * Ts);
      const cplx Id = h + Ts * zi / (1.0 - zi);
      EXPECT_LT(rel(q.KPKA, Id / p.anti_windup.T_t), 1e-12) << method << " w " << w;
      EXPECT_LT(rel(q.Kvel, 437.5 + 437.5 / 7e-3 * Id), 1e-12) << method << " w " << w;
    }
  }
}

// ---- eq. (19), (20): the MIMO loop of awca -----------------------------------------------------

TEST(Awca, EigenvaluesOfLvkEqualLv) {
  const ParamSet p;
  const fa::ModeLoop aw(p, AwMode::Awca, false);
  const std::vector<fivebar::Vec2> dirs{{0.3, 0.15}, {1, 0}, {0.2, -0.7}, {-1, 3}, {0.05, 0.05}};
  for (const auto& dir : dirs)
    for (int k = 0; k < 2; ++k) {
      const fivebar::Mat2 G = fa::gammaMatrix(dir, 10.0);
      EXPECT_EQ(G(0, 0), 0.0);
      EXPECT_EQ(G(1, 1), 0.0);
      const fivebar::Mat2 E = fa::Ek(G, k);
      EXPECT_NEAR((E * E).norm(), 0.0, 1e-15);  // E_k^2 = 0
      for (double w : logspace(1, 1e4, 40))
        for (fa::View v : {fa::View::Velocity, fa::View::Full}) {
          const Eigen::Matrix2cd M = aw.Lk(w, v, G, k);
          const cplx L = aw.L(w, v);
          Eigen::ComplexEigenSolver<Eigen::Matrix2cd> es(M);
          for (int i = 0; i < 2; ++i)
            EXPECT_LT(rel(es.eigenvalues()(i), L), 1e-9) << dir.transpose() << " w " << w;
          for (const cplx& ev : fa::eigenvalues2(M)) EXPECT_LT(rel(ev, L), 1e-9);
          // eq. (19): L_v,k = I L_v + E_k P
          if (v == fa::View::Velocity) {
            EXPECT_LT((M - (L * Eigen::Matrix2cd::Identity() + E.cast<cplx>() * aw.P(w, v))).norm(),
                      1e-12 * std::abs(L));
          }
        }
    }
  // A generic (non-triangular) coupling would not keep the eigenvalues: the test can tell.
  const Eigen::Matrix2cd M = aw.L(100.0, fa::View::Velocity) * Eigen::Matrix2cd::Identity() +
                             Eigen::Matrix2cd::Constant(0.5) * aw.P(100.0, fa::View::Velocity);
  EXPECT_GT(rel(fa::eigenvalues2(M)[0], aw.L(100.0, fa::View::Velocity)), 1e-3);
}

TEST(Awca, LociEqualAwcsLoci) {
  const fa::AnalysisResult r = fa::analyze(ParamSet{}, {});
  for (const auto& l : r.loci)
    if (l.mode == AwMode::Awca) {
      EXPECT_LT(l.eigen_spread, 1e-9);
      EXPECT_LT(l.eigen_deviation, 1e-9);
    }
}

// ---- eq. (15): describing function -------------------------------------------------------------

TEST(DescribingFunction, MatchesFirstHarmonicByQuadrature) {
  for (double a : {0.5, 1.0, 1.001, 1.05, 1.3, 2.0, 3.7, 5.0, 10.0, 42.0, 100.0}) {
    // First harmonic of sat(a sin t) (u_max = 1) over one period, composite Simpson.
    const int n = 200000;
    const double h = 2 * kPi / n;
    double b1 = 0, a1 = 0;
    for (int i = 0; i <= n; ++i) {
      const double t = i * h, y = std::clamp(a * std::sin(t), -1.0, 1.0);
      const double wgt = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
      b1 += wgt * y * std::sin(t);
      a1 += wgt * y * std::cos(t);
    }
    b1 *= h / 3 / kPi;
    a1 *= h / 3 / kPi;
    EXPECT_NEAR(fa::describingFunction(a), b1 / a, 1e-6) << "a = " << a;
    EXPECT_NEAR(a1, 0.0, 1e-9);  // memoryless and odd: no phase
  }
  EXPECT_EQ(fa::describingFunction(0.3), 1.0);
  // 4/(pi a) asymptotically
  EXPECT_NEAR(fa::describingFunction(1e4) * 1e4 * kPi / 4, 1.0, 1e-7);
}

TEST(DescribingFunction, InverseAndLocus) {
  for (double a : {1.0001, 1.5, 5.2198, 30.0, 1000.0})
    EXPECT_NEAR(fa::describingFunctionInverse(fa::describingFunction(a)) / a, 1.0, 1e-12);
  EXPECT_EQ(fa::describingFunctionInverse(1.0), 1.0);
  const fa::AnalysisResult r = fa::analyze(ParamSet{}, {});
  ASSERT_FALSE(r.df.value.empty());
  EXPECT_DOUBLE_EQ(r.df.uhat_rel.front(), 1.0);
  EXPECT_DOUBLE_EQ(r.df.uhat_rel.back(), 100.0);
  EXPECT_DOUBLE_EQ(r.df.value.front().real(), -1.0);
  for (size_t i = 1; i < r.df.value.size(); ++i) {
    EXPECT_EQ(r.df.value[i].imag(), 0.0);
    EXPECT_LT(r.df.value[i].real(), r.df.value[i - 1].real());  // towards -inf
  }
}

// ---- eq. (17): ||H_delta||_1 = T1 --------------------------------------------------------------

TEST(Norms, HdeltaL1EqualsT1) {
  // includes T2 = T_el (a repeated pole)
  for (double T2 : {0.2e-3, 1e-3, 1.75e-3, 4e-3, 6.9e-3}) {
    const AxisDesign d(1 / std::sqrt(2.0), 1e-3, 7e-3, T2);
    EXPECT_NEAR(fa::l1Norm(d.Hdelta()) / d.T1, 1.0, 1e-3) << "T2 = " << T2;
  }
  const fa::AnalysisResult r = fa::analyze(ParamSet{}, {});
  EXPECT_NEAR(r.norms.Hdelta_L1 / r.T1, 1.0, 1e-3);
  EXPECT_NEAR(r.norms.Hdelta_Hinf / r.T1, 1.0, 1e-9);
  EXPECT_TRUE(std::isinf(r.norms.Lv_Hinf));  // L_v of eq. (14) has the integrator 1/(T1 s)
  EXPECT_NEAR(r.norms.Lv_feedthrough, 0.75, 1e-15);
}

TEST(Norms, L1OfAnImpulseResponseWithASignChange) {
  // (1 - s)/(s + 1)^2: h(t) = (2t - 1) e^-t, int |h| = 4 e^-1/2 - 1 (its H-inf norm is 1)
  const Tf g{Poly{1, -1}, Poly{1, 2, 1}};
  EXPECT_NEAR(fa::l1Norm(g), 4 * std::exp(-0.5) - 1, 1e-6);
  // biproper: the impulse of D adds |D|
  EXPECT_NEAR(fa::l1Norm(Tf{Poly{3, 2}, Poly{1, 1}}), 2.0 + 1.0, 1e-6);
  EXPECT_TRUE(std::isinf(fa::l1Norm(Tf{Poly{1}, Poly{-1, 1}})));
}

TEST(Norms, Eq21Factor) {
  const fa::AnalysisResult r = fa::analyze(ParamSet{}, {});  // direction (0.3, 0.15)
  EXPECT_EQ(r.k, 0);
  EXPECT_DOUBLE_EQ(r.Gamma(1, 0), 0.5);
  EXPECT_DOUBLE_EQ(r.Gamma(0, 1), 2.0);
  EXPECT_NEAR(r.norms.eq21_per_axis[0], std::sqrt(1.25) * 7e-3, 1e-15);
  EXPECT_NEAR(r.norms.eq21_per_axis[1], std::sqrt(5.0) * 7e-3, 1e-15);
  EXPECT_DOUBLE_EQ(r.norms.eq21_factor, r.norms.eq21_per_axis[1]);
  // ||H_delta,k||_1 of eq. (19): the response to delta_k is (e_k + Gamma e_k) h(t), its Euclidean
  // norm sqrt(1 + sum gamma^2)|h|: the L1 of that equals the factor (T1 = ||H_delta||_1).
  EXPECT_NEAR(std::sqrt(1.25) * r.norms.Hdelta_L1 / r.norms.eq21_per_axis[0], 1.0, 1e-3);
}

// ---- eq. (16): harmonic balance and the Loeb criterion ------------------------------------------

TEST(HarmonicBalance, TextbookStableLimitCycle) {
  // G = K/(s + 1)^3 with a saturation: -1/N meets G at w = sqrt(3), G = -K/8; the classic
  // stable limit cycle (the locus crosses the negative real axis upwards).
  const double K = 20;
  const auto G = [&](double w) {
    const cplx s(0, w);
    return K / ((s + 1.0) * (s + 1.0) * (s + 1.0));
  };
  std::vector<double> w;
  std::vector<cplx> v;
  fa::adaptiveGrid(G, 0.01, 100, {}, w, v);
  const auto xs = fa::harmonicBalance(G, w, v);
  ASSERT_EQ(xs.size(), 1u);
  EXPECT_NEAR(xs[0].w, std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(xs[0].point.real(), -K / 8, 1e-9);
  EXPECT_NEAR(fa::describingFunction(xs[0].uhat_rel), 8 / K, 1e-12);
  EXPECT_TRUE(xs[0].stable);
  EXPECT_LT(xs[0].residual, 1e-9);
  // K < 8: no intersection
  const auto G2 = [&](double ww) { return G(ww) * (7.0 / K); };
  std::vector<double> w2;
  std::vector<cplx> v2;
  fa::adaptiveGrid(G2, 0.01, 100, {}, w2, v2);
  EXPECT_TRUE(fa::harmonicBalance(G2, w2, v2).empty());
}

TEST(HarmonicBalance, EveryIntersectionSatisfiesEq16) {
  fa::AnalysisOptions o;
  o.modes = fivebar::allModes();
  o.sampled = true;
  int count = 0;
  for (double T2f : {0.1, 0.25, 0.5, 0.9}) {
    const ParamSet p = withT2(7e-3 * T2f);
    const fa::AnalysisResult r = fa::analyze(p, o);
    for (const auto& v : r.verdicts) {
      if (v.mode == AwMode::Clamping) {
        EXPECT_FALSE(v.applicable);
        continue;
      }
      const fa::ModeLoop loop(p, v.mode, v.sampled);
      const fa::View view = v.view == "velocity" ? fa::View::Velocity : fa::View::Full;
      for (const auto& x : v.intersections) {
        ++count;
        EXPECT_LT(x.residual, 1e-6);
        EXPECT_LT(std::abs(loop.minusL(x.w, view) * fa::describingFunction(x.uhat_rel) + 1.0), 1e-6)
            << v.mode << " " << v.view << " w " << x.w;
      }
    }
  }
  EXPECT_GT(count, 0);  // at least the linear controllers' full-view intersections
}

TEST(HarmonicBalance, DefaultsLinearVsAntiWindup) {
  fa::AnalysisOptions o;
  o.modes = {AwMode::Linear, AwMode::Saturated, AwMode::Awcs, AwMode::Awca};
  o.sampled = true;
  const fa::AnalysisResult r = fa::analyze(ParamSet{}, o);
  for (bool sampled : {false, true}) {
    // the paper's Fig. 6 view: the linear locus stays off the negative real axis beyond -1
    EXPECT_FALSE(verdict(r, AwMode::Linear, "velocity", sampled).limit_cycle);
    EXPECT_GT(verdict(r, AwMode::Linear, "velocity", sampled).margin, 0.5);
    for (const AwMode m : {AwMode::Linear, AwMode::Saturated}) {
      const fa::Verdict& v = verdict(r, m, "full", sampled);
      ASSERT_EQ(v.intersections.size(), 1u) << m;
      const fa::Intersection& x = v.intersections[0];
      EXPECT_NEAR(x.w, 150, 10) << m;
      EXPECT_NEAR(x.uhat_rel, 5.0, 0.5) << m;
      EXPECT_NEAR(x.point.real(), -4.1, 0.2) << m;
      // Unstable: the locus crosses the negative real axis downwards with increasing w, so a
      // growing amplitude moves -1/N to its right (into the encircled region): it bounds the
      // region from which the saturated loop recovers (see boundary_test.cpp).
      EXPECT_FALSE(x.stable) << m;
      EXPECT_EQ(v.margin, 0.0);
    }
    for (const AwMode m : {AwMode::Awcs, AwMode::Awca})
      for (const char* view : {"velocity", "full"}) {
        const fa::Verdict& v = verdict(r, m, view, sampled);
        EXPECT_FALSE(v.limit_cycle) << m << " " << view;
        EXPECT_GT(v.margin, 0.2) << m << " " << view;
        EXPECT_LT(v.margin, 0.26) << m << " " << view;  // -> T2/T1 = 0.25 as w -> inf
      }
    EXPECT_NEAR(verdict(r, AwMode::Awcs, "velocity").min_re, -0.75, 1e-9);  // (T2 - T1)/T1
  }
}

TEST(HarmonicBalance, AntiWindupHasNoIntersectionForAnyT2) {
  fa::AnalysisOptions o;
  o.modes = {AwMode::Awcs, AwMode::Awca};
  o.sampled = true;
  for (int i = 0; i < 50; ++i) {
    const double T2 = 7e-3 * (i + 0.5) / 50;
    const fa::AnalysisResult r = fa::analyze(withT2(T2), o);
    for (const auto& v : r.verdicts) {
      EXPECT_FALSE(v.limit_cycle) << v.mode << " " << v.view << (v.sampled ? " sampled" : "")
                                  << " T2 = " << T2;
      EXPECT_GT(v.margin, 0.0);
    }
    // Continuous velocity view: Re(-L_v) = (T2 - T1)/T1 > -1 for all w, the closest approach
    // T2/T1 approached at high frequency.
    EXPECT_NEAR(verdict(r, AwMode::Awcs, "velocity").min_re, (T2 - 7e-3) / 7e-3, 1e-9);
    EXPECT_NEAR(verdict(r, AwMode::Awcs, "velocity").margin, T2 / 7e-3, 0.01);
  }
}

// ---- the sampled loop
// ----------------------------------------------------------------------------

TEST(Sampled, ControllerFiltersApproachContinuousAtLowFrequency) {
  const ParamSet p;
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  const double Ts = p.controller.Ts;
  for (const Discretization method : {Discretization::Tustin, Discretization::BackwardEuler})
    for (const Tf& g : {d.Kvel(), d.Kpos(), d.KA(), d.KD()}) {
      const fivebar::DiscreteTf gd = fivebar::discretize(g, Ts, method);
      double prev = 1e300;
      for (double w : {1000.0, 300.0, 100.0, 30.0, 10.0}) {
        const double e = rel(gd.atFrequency(w), g.atFrequency(w));
        EXPECT_LT(e, prev * 1.0001) << method << " " << g.str() << " w " << w;
        prev = e;
      }
      // Tustin: O((w Ts)^2); backward Euler: O(w Ts)
      EXPECT_LT(prev, method == Discretization::Tustin ? 1e-6 : 5e-3) << method << " " << g.str();
    }
}

TEST(Sampled, ZeroOrderHoldIsExactAtTheSamples) {
  // Step response of G_P = 1/(s (T s + 1)) at t = n Ts: y = t - T (1 - e^-t/T)
  const double T = 1e-3, Ts = 2.5e-4;
  const fivebar::DiscreteTf g = fa::zoh(Tf{Poly{1}, Poly{0, 1, T}}, Ts);
  fivebar::DiscreteFilter f(g);
  for (int n = 0; n < 200; ++n) {
    const double t = n * Ts, y = f.step(1.0);
    EXPECT_NEAR(y, t - T * (1 - std::exp(-t / T)), 1e-12) << n;
  }
  // and of G_P/s: y = t^2/2 - T t + T^2 (1 - e^-t/T)
  fivebar::DiscreteFilter fx(fa::zoh(Tf{Poly{1}, Poly{0, 0, 1, T}}, Ts));
  for (int n = 0; n < 200; ++n) {
    const double t = n * Ts, y = fx.step(1.0);
    EXPECT_NEAR(y, t * t / 2 - T * t + T * T * (1 - std::exp(-t / T)), 1e-12) << n;
  }
}

TEST(Sampled, LociApproachContinuousAtLowFrequency) {
  const ParamSet p;
  for (const AwMode m : {AwMode::Linear, AwMode::Awcs, AwMode::Backcalc}) {
    const fa::ModeLoop c(p, m, false), s(p, m, true);
    for (fa::View v : {fa::View::Velocity, fa::View::Full}) {
      EXPECT_LT(rel(s.minusL(5.0, v), c.minusL(5.0, v)), 1e-3) << m;
      EXPECT_GT(rel(s.minusL(3000.0, v), c.minusL(3000.0, v)), 1e-3)
          << m;  // the hold's delay shows
    }
  }
}

// ---- margins
// -------------------------------------------------------------------------------------

TEST(Margins, NominalLoops) {
  fa::AnalysisOptions o;
  o.sampled = true;
  const fa::AnalysisResult r = fa::analyze(ParamSet{}, o);
  const ParamSet p;
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  const auto Lvel = [&](double w) { return d.Kvel().atFrequency(w) * d.Gp().atFrequency(w); };
  // crossover: |L| = 1 there, the phase margin from its argument
  EXPECT_NEAR(std::abs(Lvel(r.velocity.w_c)), 1.0, 1e-9);
  EXPECT_NEAR(r.velocity.phase_margin_deg, 180 + std::arg(Lvel(r.velocity.w_c)) * 180 / kPi, 1e-9);
  // symmetrical optimum: phase = -180 + atan(w T_I) - atan(w T_el) > -180: no phase crossover
  EXPECT_TRUE(std::isinf(r.velocity.gain_margin_db));
  EXPECT_GT(r.velocity.phase_margin_deg, 40);
  EXPECT_LT(r.velocity.phase_margin_deg, 60);
  // sampled: the hold and the computation delay cost phase and create a phase crossover
  EXPECT_LT(r.velocity_sampled.phase_margin_deg, r.velocity.phase_margin_deg);
  EXPECT_TRUE(std::isfinite(r.velocity_sampled.gain_margin_db));
  EXPECT_GT(r.velocity_sampled.gain_margin_db, 6);
  // position loop: K_pos T_vel / s, about V2 at crossover
  const auto Lpos = [&](double w) {
    const cplx s(0, w), KG = d.Kvel()(s) * d.Gp()(s);
    return d.Kpos()(s) * KG / (1.0 + KG) / s;
  };
  EXPECT_NEAR(std::abs(Lpos(r.position.w_c)), 1.0, 1e-9);
  EXPECT_NEAR(r.position.w_c, d.c.V2, 0.2 * d.c.V2);
  EXPECT_GT(r.position.phase_margin_deg, 45);
  EXPECT_LT(std::abs(std::arg(Lpos(r.position.w_180)) - kPi), 1e-6);
  EXPECT_NEAR(r.position.gain_margin_db, -20 * std::log10(std::abs(Lpos(r.position.w_180))), 1e-9);
  // the cascade broken at u is conditionally stable: its gain reduction margin is where the
  // saturation's describing function destabilizes it (-L_full = -4.125 at 150.8 rad/s)
  const fa::Verdict& v = verdict(r, AwMode::Linear, "full");
  ASSERT_EQ(v.intersections.size(), 1u);
  EXPECT_NEAR(r.cascade_u.w_180_low, v.intersections[0].w, 1e-6 * v.intersections[0].w);
  EXPECT_NEAR(r.cascade_u.gain_reduction_margin_db,
              20 * std::log10(-v.intersections[0].point.real()), 1e-6);
}

// ---- outputs and errors
// --------------------------------------------------------------------------

TEST(Output, JsonAndCsv) {
  fa::AnalysisOptions o;
  o.sampled = true;
  const fa::AnalysisResult r = fa::analyze(ParamSet{}, o);
  EXPECT_EQ(r.loci.size(), 3u * 2u * 2u);
  const std::string csv = fa::lociCsv(r);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "mode,view,sampled,w,re,im");
  size_t rows = 0, points = 0;
  while (std::getline(in, line)) ++rows;
  for (const auto& l : r.loci) {
    points += l.w.size();
    EXPECT_GT(l.w.size(), 50u);
    for (size_t i = 1; i < l.w.size(); ++i) EXPECT_GT(l.w[i], l.w[i - 1]);
    EXPECT_DOUBLE_EQ(l.w.front(), r.w_min);
    EXPECT_DOUBLE_EQ(l.w.back(), l.sampled ? r.w_nyquist : r.w_max);
  }
  EXPECT_EQ(rows, points);
  const nlohmann::json j = fa::toJson(r);
  const nlohmann::json back = nlohmann::json::parse(j.dump());
  EXPECT_EQ(back["verdicts"].size(), r.verdicts.size());
  EXPECT_DOUBLE_EQ(back["cascade"]["V1"].get<double>(), 437.5);
  EXPECT_TRUE(back["norms"]["Lv_Hinf"].is_null());  // +inf
  EXPECT_EQ(back["loci"][0]["w"].size(), r.loci[0].w.size());
  const std::string text = fa::report(r);
  EXPECT_NE(text.find("V1 = 437.5"), std::string::npos);
  EXPECT_NE(text.find("unstable"), std::string::npos);
}

TEST(Output, AdaptiveGridFollowsTheBends) {
  const fa::AnalysisResult r = fa::analyze(ParamSet{}, {});
  const fa::GridSettings g;
  for (const auto& l : r.loci) {
    double turn = 0, step = 0, dmin = 1e9, dmax = 0;
    for (size_t i = 1; i < l.value.size(); ++i) {
      const cplx c = l.value[i] - l.value[i - 1];
      step = std::max(
          step, std::abs(c) /
                    std::max(std::min(std::abs(l.value[i]), std::abs(l.value[i - 1])), g.floor));
      if (i + 1 < l.value.size())
        turn = std::max(turn, std::abs(std::arg((l.value[i + 1] - l.value[i]) / c)) * 180 / kPi);
      const double d = std::log(l.w[i] / l.w[i - 1]);
      dmin = std::min(dmin, d);
      dmax = std::max(dmax, d);
    }
    // successive chords stay within a few degrees; no chord is long relative to the locus
    EXPECT_LT(turn, 3 * g.max_bend_deg) << l.mode << " " << l.view;
    EXPECT_LE(step, g.max_rel_step * (1 + 1e-9)) << l.mode << " " << l.view;
    // where the locus bends the grid is far from log-uniform
    if (l.view == "full") {
      EXPECT_GT(dmax / dmin, 4.0) << l.mode << " " << l.view;
    }
  }
  // A sharp resonance (zeta = 0.005): the grid concentrates around it.
  const auto res = [](double w) {
    const cplx s(0, w);
    return 1.0 / (s * s + 0.01 * s + 1.0);
  };
  std::vector<double> w;
  std::vector<cplx> v;
  fa::adaptiveGrid(res, 0.01, 100, g, w, v);
  const auto count = [&](double a, double b) {
    return std::count_if(w.begin(), w.end(), [&](double x) { return x >= a && x <= b; });
  };
  EXPECT_GE(count(0.98, 1.02), 40);  // a log-uniform grid of 6 per decade has no node there
  EXPECT_LE(count(0.01, 0.1), 25);
  EXPECT_LT(w.size(), 1000u);
}

TEST(Errors, BadInputThrowsParamError) {
  fa::AnalysisOptions o;
  // A mode is an enum now: a bad mode name is refused where names are read (CLI, JSON).
  EXPECT_THROW(fivebar::parseEnum<AwMode>("nonsense", "modes"), fivebar::ParamError);
  EXPECT_THROW(fa::analyze(withT2(8e-3), {}), fivebar::ParamError);  // eq. (14): T2 < T1
  fa::AnalysisOptions o2;
  o2.direction = fivebar::Vec2::Zero();
  EXPECT_THROW(fa::analyze(ParamSet{}, o2), fivebar::ParamError);
  fa::AnalysisOptions o3;
  o3.realization = "KX";
  EXPECT_THROW(fa::analyze(ParamSet{}, o3), fivebar::ParamError);
}

TEST(Numerics, ExpmAndStateSpace) {
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, -4, 0;  // rotation at 2 rad/s
  const Eigen::MatrixXd E = fa::expm(A * 3.0);
  EXPECT_NEAR(E(0, 0), std::cos(6.0), 1e-13);
  EXPECT_NEAR(E(0, 1), std::sin(6.0) / 2, 1e-13);
  const Tf g{Poly{2, 1}, Poly{6, 5, 1}};
  const fa::StateSpace ss = fa::toStateSpace(g);
  for (double w : {0.1, 1.0, 10.0}) {
    const cplx s(0, w);
    const Eigen::MatrixXcd R = (s * Eigen::MatrixXcd::Identity(2, 2) - ss.A.cast<cplx>()).inverse();
    const cplx v = (ss.C.cast<cplx>() * R * ss.B.cast<cplx>())(0, 0) + ss.D;
    EXPECT_LT(rel(v, g(s)), 1e-13);
  }
  const auto p = fa::poles(g);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(std::min(p[0].real(), p[1].real()), -3.0, 1e-12);
  EXPECT_NEAR(std::max(p[0].real(), p[1].real()), -2.0, 1e-12);
}
