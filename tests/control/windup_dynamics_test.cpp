// Eq. (13a) on the velocity loop: y - y_l = H_delta delta, sample by sample.
//
// The velocity loop alone (makeVelocityLoop) drives per axis the plant of eq. (10) from u to
// the velocity y = x', T_el y'' + y' = v, integrated exactly here over each sample with v held.
// The same velocity reference (with its acceleration feed-forward) is run once with the
// saturation (y, u, v) and once in mode `linear` (y_l). In discrete time the loop of eq. (13c)
// with S = T = 1 gives
//   H_delta = G_Pd (1 + K_Pd G_Pd)^-1 (1 + K_Pd K_Ad)
// with K_Pd, K_Ad the Tustin filters of K_vel and K_A and G_Pd the ZOH discretization of
// 1/((T_el s + 1) s); `saturated` is the case K_A = 0; for awca eq. (19) gives
// H_delta,k = H_delta (I + E_k), E_k = Gamma e_k e_k^T applied to delta at each sample.
// H_delta is formed as a rational function in z^-1 (Poly arithmetic) and run on delta = v - u;
// the result must equal y - y_l within 1e-9 of max |y - y_l|.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "control_test_util.hpp"
#include "core/control/anti_windup.hpp"
#include "core/control/design.hpp"

namespace fivebar {
namespace {

using testing::RationalFilter;

struct LoopRun {
  std::vector<Vec2> y, u, v, gamma;
  std::vector<int> k;
};

/// Per-axis exact ZOH of T x''' + x'' = v for the velocity y = x' and acceleration a = x''.
struct AxisPlant {
  double y = 0, a = 0;
  void step(double v, double Ts, double T) {
    const double e = std::exp(-Ts / T);
    y += T * (1 - e) * a + (Ts - T * (1 - e)) * v;
    a = e * a + (1 - e) * v;
  }
};

/// A smooth velocity reference: rises over T_up with a quintic profile to W, holds, falls back
/// over T_up; a_ff its derivative. Peak acceleration per axis = 1.875 W / T_up.
struct VelocityRef {
  Vec2 W;
  double T_up = 0.02, t_hold = 0.03;
  void at(double t, Vec2& w, Vec2& a) const {
    const auto rise = [&](double tau, double& s, double& ds) {
      tau = std::clamp(tau, 0.0, 1.0);
      s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
      ds = 30 * tau * tau * (1 - tau) * (1 - tau) / T_up;
    };
    double s1, d1, s2, d2;
    rise(t / T_up, s1, d1);
    rise((t - T_up - t_hold) / T_up, s2, d2);
    w = W * (s1 - s2);
    a = W * (d1 - d2);
  }
};

LoopRun runVelocityLoop(AwMode mode, const ParamSet& p, const VelocityRef& ref, double umax,
                        int n) {
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  auto loop = makeVelocityLoop(mode, d, p.anti_windup, p.controller.Ts, Discretization::Tustin);
  AxisPlant plant[2];
  LoopRun r;
  for (int i = 0; i < n; ++i) {
    Vec2 w, a;
    ref.at(i * p.controller.Ts, w, a);
    VelocityLoopInput in;
    const Vec2 y(plant[0].y, plant[1].y);
    in.e = w - y;
    in.a_ff = a;
    in.u_max = Vec2(umax, umax);
    in.xd_ref = w;
    const VelocityLoopOutput out = loop->step(in);
    r.y.push_back(y);
    r.u.push_back(out.u);
    r.v.push_back(out.v);
    r.k.push_back(out.k);
    r.gamma.push_back(out.gamma);
    for (int ax = 0; ax < 2; ++ax) plant[ax].step(out.v[ax], p.controller.Ts, p.plant.T_el);
  }
  return r;
}

Poly polyOf(const std::vector<double>& c) {
  return Poly(c);
}

/// The discrete rational functions of the loop, in w = z^-1.
struct DiscreteLoop {
  Poly Ng, Dg, Nk, Dk, Na, Da;
  /// H_delta = G_Pd (1 + K_Pd G_Pd)^-1 (1 + K_Pd K_Ad) as num/den.
  Poly hNum(bool withKA) const { return withKA ? Ng * (Dk * Da + Nk * Na) : Ng * Dk; }
  Poly hDen(bool withKA) const { return withKA ? (Dg * Dk + Nk * Ng) * Da : Dg * Dk + Nk * Ng; }
  /// The same H_delta as two stable stages (better conditioned than the product):
  /// (Dk Da + Nk Na)/Da, then Ng/(Dg Dk + Nk Ng). The integrators of G_Pd and K_Pd (the roots
  /// w = 1 of Dg and Dk) cancel exactly in this form.
  std::vector<std::pair<Poly, Poly>> hStages(bool withKA) const {
    if (!withKA) return {{Ng * Dk, Dg * Dk + Nk * Ng}};
    return {{Dk * Da + Nk * Na, Da}, {Ng, Dg * Dk + Nk * Ng}};
  }
};

DiscreteLoop discreteLoop(const ParamSet& p) {
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  const double Ts = p.controller.Ts, T = p.plant.T_el, e = std::exp(-Ts / T);
  DiscreteLoop L;
  // ZOH of 1/((T s + 1) s) from v to the velocity.
  const double g1 = Ts - T * (1 - e);
  L.Ng = Poly{0.0, g1, T * (1 - e) * (1 - e) - e * g1};
  L.Dg = Poly{1.0, -1.0} * Poly{1.0, -e};
  const DiscreteTf kp = tustin(d.Kvel(), Ts), ka = tustin(d.KA(), Ts);
  L.Nk = polyOf(kp.b);
  L.Dk = polyOf(kp.a);
  L.Na = polyOf(ka.b);
  L.Da = polyOf(ka.a);
  return L;
}

/// Runs delta through H (a cascade of stages) and compares with y - y_l on both axes; returns
/// the worst error relative to max |y - y_l| (over both axes).
double eq13aError(const LoopRun& sat, const LoopRun& lin, const std::vector<Vec2>& deltaIn,
                  const std::vector<std::pair<Poly, Poly>>& stages, double* ydMaxOut = nullptr) {
  double err = 0, ydMax = 0;
  for (int ax = 0; ax < 2; ++ax) {
    std::vector<double> pred, yd;
    for (size_t i = 0; i < sat.y.size(); ++i) {
      pred.push_back(deltaIn[i][ax]);
      yd.push_back(sat.y[i][ax] - lin.y[i][ax]);
    }
    for (const auto& [num, den] : stages) pred = RationalFilter(num, den).run(pred);
    for (size_t i = 0; i < yd.size(); ++i) {
      ydMax = std::max(ydMax, std::abs(yd[i]));
      err = std::max(err, std::abs(pred[i] - yd[i]));
    }
  }
  if (ydMaxOut) *ydMaxOut = ydMax;
  return ydMax > 0 ? err / ydMax : err;
}

std::vector<Vec2> plainDelta(const LoopRun& r) {
  std::vector<Vec2> d;
  for (size_t i = 0; i < r.u.size(); ++i) d.push_back(r.v[i] - r.u[i]);
  return d;
}

/// (I + E_k) delta: delta_k unchanged, delta_i + gamma(i,k) delta_k for the other axis.
std::vector<Vec2> coupledDelta(const LoopRun& r) {
  std::vector<Vec2> d = plainDelta(r);
  for (size_t n = 0; n < d.size(); ++n) {
    const int k = r.k[n];
    if (k < 0) continue;
    const int i = 1 - k;
    d[n][i] += r.gamma[n][i] * d[n][k];
  }
  return d;
}

const double kUmax = 25.0;
constexpr int kSamples = 600;  // 0.15 s: rise, hold, fall and the recovery

VelocityRef overloadRef() {
  VelocityRef r;
  // axis 0 at 1.6x, axis 1 at 0.6x the bound (peak acceleration 1.875 W / T_up).
  r.W = Vec2(1.6 * kUmax, 0.6 * kUmax) * r.T_up / 1.875;
  return r;
}

double maxAbsDelta(const LoopRun& r) {
  double m = 0;
  for (size_t i = 0; i < r.u.size(); ++i) m = std::max(m, (r.v[i] - r.u[i]).cwiseAbs().maxCoeff());
  return m;
}

TEST(WindupDynamics, KAAndKDRealizeEquation14) {
  // eq. (13c), (13d) with S = T = 1 evaluated from K_P = K_vel, G_P and the design's K_A (K_D = 0)
  // or K_D (K_A = 0) must give eq. (14): P = (T2 s + 1)/(T1 s), H_delta = T1/((T_el s + 1)(T2 s +
  // 1)), L_v = -((T2 - T1) s + 1)/(T1 s), at every frequency; and K_A = K_D = 0 is the plain linear
  // loop L_v = -K_P G_P. Checked for the defaults and for another design.
  for (const AxisDesign& d :
       {AxisDesign(std::sqrt(0.5), 1e-3, 7e-3, 1.75e-3), AxisDesign(1.2, 2e-3, 9e-3, 4e-3)}) {
    const Tf zero = Tf::constant(0.0);
    for (double w = 0.1; w < 1e5; w *= 1.6) {
      const cplx s(0, w);
      const cplx P = (d.T2 * s + 1.0) / (d.T1 * s),
                 H = d.T1 / ((d.T_el * s + 1.0) * (d.T2 * s + 1.0));
      const cplx Lv = -((d.T2 - d.T1) * s + 1.0) / (d.T1 * s);
      const GlawcResponse a = glawcAt(s, d.Gp(), d.Kvel(), d.KA(), zero);
      EXPECT_LT(std::abs(a.P - P), 1e-9 * std::abs(P)) << "K_A, w = " << w;
      EXPECT_LT(std::abs(a.Hdelta - H), 1e-9 * std::abs(H)) << "K_A, w = " << w;
      EXPECT_LT(std::abs(a.Lv - Lv), 1e-9 * std::abs(Lv)) << "K_A, w = " << w;
      const GlawcResponse b = glawcAt(s, d.Gp(), d.Kvel(), zero, d.KD());
      EXPECT_LT(std::abs(b.P - P), 1e-9 * std::abs(P)) << "K_D, w = " << w;
      EXPECT_LT(std::abs(b.Hdelta - H), 1e-9 * std::abs(H)) << "K_D, w = " << w;
      // The design's own closed forms agree.
      EXPECT_LT(std::abs(d.P()(s) - P), 1e-12 * std::abs(P));
      EXPECT_LT(std::abs(d.Hdelta()(s) - H), 1e-12 * std::abs(H));
      EXPECT_LT(std::abs(d.Lv()(s) - Lv), 1e-12 * std::abs(Lv));
      const GlawcResponse l = glawcAt(s, d.Gp(), d.Kvel(), zero, zero);
      EXPECT_LT(std::abs(l.Lv - d.LvLinear()(s)), 1e-9 * std::abs(l.Lv)) << "linear, w = " << w;
      EXPECT_LT(std::abs(l.Lv + d.Kvel()(s) * d.Gp()(s)), 1e-9 * std::abs(l.Lv))
          << "linear, w = " << w;
    }
    // L_v(inf) = 1 - T2/T1, the feedthrough of the algebraic loop.
    EXPECT_NEAR(d.LvInf(), 1 - d.T2 / d.T1, 1e-15);
    EXPECT_NEAR(std::real(glawcAt(cplx(0, 1e9), d.Gp(), d.Kvel(), d.KA(), Tf::constant(0.0)).Lv),
                d.LvInf(), 1e-6);
  }
}

TEST(WindupDynamics, DiscreteHdeltaHasTheDesignedGain) {
  // eq. (14): H_delta(0) = T1; the discrete H_delta keeps the DC gain (Tustin and ZOH both do)
  // and follows T1/((T_el s + 1)(T2 s + 1)) at low frequency.
  const ParamSet p;
  const DiscreteLoop L = discreteLoop(p);
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  const Poly n = L.hNum(true), den = L.hDen(true);
  EXPECT_NEAR(n(1.0) / den(1.0), p.anti_windup.T1, 1e-9 * p.anti_windup.T1);
  for (double w : {1.0, 10.0, 30.0}) {
    const cplx zi = std::polar(1.0, -w * p.controller.Ts);
    const cplx hd = n(zi) / den(zi), hc = d.Hdelta().atFrequency(w);
    EXPECT_LT(std::abs(hd - hc), 0.02 * std::abs(hc)) << "w = " << w;
  }
}

TEST(WindupDynamics, Eq13aHoldsForAwcs) {
  const ParamSet p;
  const VelocityRef ref = overloadRef();
  const LoopRun sat = runVelocityLoop(AwMode::Awcs, p, ref, kUmax, kSamples);
  const LoopRun lin = runVelocityLoop(AwMode::Linear, p, ref, kUmax, kSamples);
  ASSERT_GT(maxAbsDelta(sat), 5.0);  // the saturation really acts
  const DiscreteLoop L = discreteLoop(p);
  double ydMax = 0;
  const double err = eq13aError(sat, lin, plainDelta(sat), L.hStages(true), &ydMax);
  std::cout << "[eq. 13a, awcs] max |y - y_l| = " << ydMax << " m/s, worst relative error " << err
            << "\n";
  EXPECT_GT(ydMax, 1e-3);
  EXPECT_LT(err, 1e-9);
  // Without the anti-windup factor (1 + K_P K_A) the prediction is wrong: the check can tell.
  EXPECT_GT(eq13aError(sat, lin, plainDelta(sat), L.hStages(false)), 1e-2);
}

TEST(WindupDynamics, Eq13aHoldsForSaturatedWithKAZero) {
  const ParamSet p;
  const VelocityRef ref = overloadRef();
  const LoopRun sat = runVelocityLoop(AwMode::Saturated, p, ref, kUmax, kSamples);
  const LoopRun lin = runVelocityLoop(AwMode::Linear, p, ref, kUmax, kSamples);
  ASSERT_GT(maxAbsDelta(sat), 5.0);
  const DiscreteLoop L = discreteLoop(p);
  double ydMax = 0;
  const double err = eq13aError(sat, lin, plainDelta(sat), L.hStages(false), &ydMax);
  std::cout << "[eq. 13a, saturated] max |y - y_l| = " << ydMax << " m/s, worst relative error "
            << err << "\n";
  EXPECT_GT(ydMax, 1e-3);
  EXPECT_LT(err, 1e-9);
  EXPECT_GT(eq13aError(sat, lin, plainDelta(sat), L.hStages(true)), 1e-2);
}

TEST(WindupDynamics, Eq13aHoldsForAwcaWithTheScheduledCoupling) {
  const ParamSet p;
  const VelocityRef ref = overloadRef();
  const LoopRun sat = runVelocityLoop(AwMode::Awca, p, ref, kUmax, kSamples);
  const LoopRun lin = runVelocityLoop(AwMode::Linear, p, ref, kUmax, kSamples);
  ASSERT_GT(maxAbsDelta(sat), 5.0);
  // Axis 0 is the saturated one; gamma(1,0) = W_1/W_0 = 0.375 (eq. 18).
  int scheduled = 0;
  for (size_t n = 0; n < sat.k.size(); ++n)
    if (sat.k[n] == 0) {
      ++scheduled;
      EXPECT_NEAR(sat.gamma[n][1], 0.6 / 1.6, 1e-12) << "sample " << n;
    }
  ASSERT_GT(scheduled, 10);
  const DiscreteLoop L = discreteLoop(p);
  double ydMax = 0;
  const double err = eq13aError(sat, lin, coupledDelta(sat), L.hStages(true), &ydMax);
  std::cout << "[eq. 13a/19, awca] max |y - y_l| = " << ydMax << " m/s, worst relative error "
            << err << " (" << scheduled << " scheduled samples)\n";
  EXPECT_GT(ydMax, 1e-3);
  EXPECT_LT(err, 1e-9);
  // The coupling matters: the plain per-axis H_delta of delta misses the other axis' motion.
  EXPECT_GT(eq13aError(sat, lin, plainDelta(sat), L.hStages(true)), 1e-2);
  // And the coupling keeps the velocity difference along the reference (eq. 22): with only
  // axis 0 saturating, (I + E_k) delta = (1, gamma) delta_0, so y - y_l stays in the ratio
  // gamma = 0.375 at every sample.
  for (size_t n = 0; n < sat.k.size(); ++n) {
    const Vec2 dy = sat.y[n] - lin.y[n];
    if (std::abs(dy[0]) < 1e-3 * ydMax) continue;
    EXPECT_NEAR(dy[1] / dy[0], 0.375, 1e-6) << "sample " << n;
  }
}

}  // namespace
}  // namespace fivebar
