// The unsaturated closed loop is the linear cascade of eq. (10)-(12): with the controller's model
// equal to the plant and mode `linear`, each Cartesian axis behaves as the discrete LTI loop
//   x'' = u/(T_el s + 1) (ZOH over Ts),  xdot_cmd = xdot_ref + K_pos (x_ref - x),
//   u = xddot_ref + K_vel (xdot_cmd - xdot),   K_pos, K_vel Tustin at Ts (eq. 11, 12),
// built here independently as a state-space model (plant by the matrix exponential, filters by
// the bilinear map written out by hand) and compared sample by sample.
//   ideal plant: exact ZOH, so the loop must agree to rounding (bound 1e-9 of the excursion);
//   model plant: the nonlinear robot linearized by eq. (9). Two residuals remain: the RK4 error of
//   the plant integration, about 1.1e-6 of the excursion with one sub-step (4th order: 4 sub-steps
//   cut it by ~19x down to the next floor), and a second-order nonlinear term (the inverter lag
//   acts on joint torques while M_q J^-1 changes with the motion), 5.7e-8 of a 1 um step but
//   5.7e-5 of a 1 mm step. On a 1 um step the RK4 error dominates: bound 2e-6 of the step; on the
//   1 mm step and a 4.5 mm smooth motion the bounds are 1e-4 and 2e-6 of the excursion.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <iostream>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "control_test_util.hpp"
#include "core/control/controller.hpp"
#include "core/control/design.hpp"
#include "core/sim/model_plant.hpp"
#include "core/sim/simulator.hpp"

namespace fivebar {
namespace {

using testing::customParams;
using testing::line;
using testing::rest;
using testing::tustinFirstOrder;

// One affine expression in (z, r): z = (x, xdot, xddot, s_pos, s_vel), r = (x_ref, xdot_ref,
// xddot_ref), packed as coefficients [z0..z4 | r0..r2].
using Lin = Eigen::Matrix<double, 1, 8>;
Lin zv(int i) {
  Lin l = Lin::Zero();
  l[i] = 1;
  return l;
}
Lin rv(int j) {
  Lin l = Lin::Zero();
  l[5 + j] = 1;
  return l;
}

/// The discrete closed loop of one axis: z[n+1] = Phi z[n] + Gam r[n], u[n] = Cu z[n] + Du r[n].
struct AxisLoop {
  Eigen::Matrix<double, 5, 5> Phi;
  Eigen::Matrix<double, 5, 3> Gam;
  Eigen::Matrix<double, 1, 5> Cu;
  Eigen::Matrix<double, 1, 3> Du;
};

AxisLoop buildAxisLoop(const AxisDesign& d, double Ts, double T_el_plant) {
  // Plant (eq. 10) x''' = (u - x'')/T_el, state (x, x', x''): ZOH by exp([[A, B], [0, 0]] Ts).
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M(0, 1) = 1;
  M(1, 2) = 1;
  M(2, 2) = -1 / T_el_plant;
  M(2, 3) = 1 / T_el_plant;
  const Eigen::Matrix4d E = (M * Ts).exp();
  const Eigen::Matrix3d Phip = E.topLeftCorner<3, 3>();
  const Eigen::Vector3d Gamp = E.topRightCorner<3, 1>();

  // Filters in direct form II transposed: y = b0 e + s, s' = b1 e - a1 y (a0 normalized to 1).
  const testing::FirstOrderTustin kp = tustinFirstOrder(d.Kpos(), Ts),
                                  kv = tustinFirstOrder(d.Kvel(), Ts);
  const double bp0 = kp.num.c[0] / kp.den.c[0], bp1 = kp.num.c[1] / kp.den.c[0],
               ap1 = kp.den.c[1] / kp.den.c[0];
  const double bv0 = kv.num.c[0] / kv.den.c[0], bv1 = kv.num.c[1] / kv.den.c[0],
               av1 = kv.den.c[1] / kv.den.c[0];

  const Lin ep = rv(0) - zv(0);     // position error
  const Lin c1 = bp0 * ep + zv(3);  // K_pos output
  const Lin xdcmd = rv(1) + c1;     // velocity feed-forward + K_pos (eq. 11)
  const Lin e = xdcmd - zv(1);      // velocity error
  const Lin c2 = bv0 * e + zv(4);   // K_vel output
  const Lin u = rv(2) + c2;         // acceleration feed-forward + K_vel
  const Lin s1n = bp1 * ep - ap1 * c1;
  const Lin s2n = bv1 * e - av1 * c2;
  std::array<Lin, 5> next;
  for (int i = 0; i < 3; ++i)
    next[i] = Phip(i, 0) * zv(0) + Phip(i, 1) * zv(1) + Phip(i, 2) * zv(2) + Gamp[i] * u;
  next[3] = s1n;
  next[4] = s2n;
  AxisLoop L;
  for (int i = 0; i < 5; ++i) {
    L.Phi.row(i) = next[i].head<5>();
    L.Gam.row(i) = next[i].tail<3>();
  }
  L.Cu = u.head<5>();
  L.Du = u.tail<3>();
  return L;
}

struct Response {
  std::vector<Vec2> x, u;
};

/// Runs the LTI loop on both axes from rest at x0 for the given references.
Response runLti(const AxisLoop& L, const Vec2& x0, const std::vector<std::array<Vec2, 3>>& refs) {
  Response out;
  std::array<Eigen::Matrix<double, 5, 1>, 2> z;
  for (int a = 0; a < 2; ++a) {
    z[a].setZero();
    z[a][0] = x0[a];
  }
  for (const auto& r3 : refs) {
    Vec2 x, u;
    for (int a = 0; a < 2; ++a) {
      const Eigen::Vector3d r(r3[0][a], r3[1][a], r3[2][a]);
      x[a] = z[a][0];
      u[a] = (L.Cu * z[a] + L.Du * r)(0, 0);
      z[a] = L.Phi * z[a] + L.Gam * r;
    }
    out.x.push_back(x);
    out.u.push_back(u);
  }
  return out;
}

/// Drives Controller (mode linear) and a plant from rest at x0 towards the constant x_ref.
Response runStep(const ParamSet& p, Plant& plant, const Vec2& x0, const Vec2& xref, int n) {
  Controller ctrl(p, AwMode::Linear);
  plant.reset(x0);
  Reference ref;
  ref.x = xref;
  Response out;
  for (int i = 0; i < n; ++i) {
    const PlantOutput& po = plant.output();
    EXPECT_TRUE(po.ok) << po.error;
    const ControllerOutput co = plant.takesTorque()
                                    ? ctrl.step(ref, po.q, po.qd)
                                    : ctrl.stepCartesian(ref, po.x, po.xd, po.q, po.qd);
    out.x.push_back(po.x);
    out.u.push_back(co.u);
    plant.step({co.v, co.tau}, p.controller.Ts);
  }
  return out;
}

struct Deviation {
  double x = 0, u = 0;
};
Deviation compare(const Response& a, const Response& b) {
  Deviation d;
  EXPECT_EQ(a.x.size(), b.x.size());
  for (size_t i = 0; i < std::min(a.x.size(), b.x.size()); ++i) {
    d.x = std::max(d.x, (a.x[i] - b.x[i]).cwiseAbs().maxCoeff());
    d.u = std::max(d.u, (a.u[i] - b.u[i]).cwiseAbs().maxCoeff());
  }
  return d;
}
double maxUAbs(const Response& r) {
  double m = 0;
  for (const Vec2& u : r.u) m = std::max(m, u.cwiseAbs().maxCoeff());
  return m;
}

const Vec2 kX0(0.02, 0.33);         // a central pose of the default robot (m)
const Vec2 kStep(1.0e-3, -0.5e-3);  // the position step (m)
constexpr int kStepSamples = 400;   // 0.1 s: the step response has settled

std::vector<std::array<Vec2, 3>> constantRef(const Vec2& x, int n) {
  return std::vector<std::array<Vec2, 3>>(static_cast<size_t>(n), {x, Vec2::Zero(), Vec2::Zero()});
}

TEST(CascadeLinear, DesignMatchesEquation12AndDefaults) {
  // eq. (12) with D = 1/sqrt(2), T_el = 1 ms: the values of defaults.md.
  const ParamSet p;
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  EXPECT_NEAR(d.c.V1, 437.5, 1e-9);
  EXPECT_NEAR(d.c.T_I, 7e-3, 1e-15);
  EXPECT_NEAR(d.c.V2, 125.0, 1e-9);
  EXPECT_NEAR(d.c.T_R, 4e-3, 1e-15);
  EXPECT_NEAR(d.c.T_L, 7e-3, 1e-15);
  // And for another damping, against eq. (12) written out.
  const double D = 1.3, T = 2e-3, D2 = D * D;
  const CascadeDesign c = CascadeDesign::fromDamping(D, T);
  EXPECT_DOUBLE_EQ(c.V1, (5 * D2 + 1) / (16 * D2 * T));
  EXPECT_DOUBLE_EQ(c.T_I, 4 * T * (5 * D2 + 1) / (1 + 2 * D2));
  EXPECT_DOUBLE_EQ(c.V2, 1 / (4 * T * (1 + 2 * D2)));
  EXPECT_DOUBLE_EQ(c.T_R, 4 * T);
  EXPECT_DOUBLE_EQ(c.T_L, c.T_I);
  // eq. (11) as transfer functions.
  const cplx s(3.0, 250.0);
  EXPECT_LT(std::abs(d.Kvel()(s) - d.c.V1 * (d.c.T_I * s + 1.0) / (d.c.T_I * s)), 1e-9);
  EXPECT_LT(std::abs(d.Kpos()(s) - d.c.V2 * (d.c.T_R * s + 1.0) / (d.c.T_L * s + 1.0)), 1e-9);
  EXPECT_LT(std::abs(d.Gp()(s) - 1.0 / ((d.T_el * s + 1.0) * s)), 1e-15);
}

TEST(CascadeLinear, TustinOfTheCascadeFiltersIsTheWarpedContinuousResponse) {
  // H_d(e^{j w Ts}) = H(j (2/Ts) tan(w Ts/2)) for the bilinear map, at many frequencies.
  const ParamSet p;
  const double Ts = p.controller.Ts;
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  for (const Tf& g : {d.Kpos(), d.Kvel(), d.KA(), d.KD()}) {
    const DiscreteTf gd = tustin(g, Ts);
    for (double w = 1.0; w < 0.9 * std::numbers::pi / Ts; w *= 1.37) {
      const cplx hd = gd.atFrequency(w), hc = g.atFrequency(2 / Ts * std::tan(w * Ts / 2));
      EXPECT_LT(std::abs(hd - hc), 1e-9 * std::abs(hc)) << g.str() << " at w = " << w;
    }
  }
}

TEST(CascadeLinear, StepOnIdealPlantIsTheDiscreteCascade) {
  const ParamSet p;
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  const AxisLoop L = buildAxisLoop(d, p.controller.Ts, p.plant.T_el);
  IdealPlant plant(FiveBar(p.robot), PlantSettings{p.plant.T_el, 1});
  const Response sim = runStep(p, plant, kX0, kX0 + kStep, kStepSamples);
  const Response lti = runLti(L, kX0, constantRef(kX0 + kStep, kStepSamples));
  // The LTI loop itself: settles at the target with the cascade's overshoot-free-ish shape.
  EXPECT_NEAR(lti.x.back()[0], kX0[0] + kStep[0], 1e-3 * kStep.norm());
  EXPECT_GT(maxUAbs(lti), 1.0);  // a real excursion, not a trivial zero response
  const Deviation dev = compare(sim, lti);
  std::cout << "[ideal step] max |x - x_lti| = " << dev.x << " m, max |u - u_lti| = " << dev.u
            << " m/s^2 (step " << kStep.norm() << " m, peak |u| " << maxUAbs(lti) << ")\n";
  EXPECT_LT(dev.x, 1e-9 * kStep.norm());
  EXPECT_LT(dev.u, 1e-9 * maxUAbs(lti));
}

TEST(CascadeLinear, StepOnModelPlantIsTheCascadeUpToIntegrationError) {
  ParamSet p;
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  const AxisLoop L = buildAxisLoop(d, p.controller.Ts, p.plant.T_el);
  // A 1 um step: linear regime, the RK4 error dominates.
  const Vec2 tiny = kStep * 1e-3;
  const Response ltiTiny = runLti(L, kX0, constantRef(kX0 + tiny, kStepSamples));
  Deviation dev[2];
  const int substeps[2] = {1, 4};
  for (int k = 0; k < 2; ++k) {
    ModelPlant plant(FiveBar(p.robot), PlantSettings{p.plant.T_el, substeps[k]});
    dev[k] = compare(runStep(p, plant, kX0, kX0 + tiny, kStepSamples), ltiTiny);
    std::cout << "[model 1 um step, " << substeps[k]
              << " RK4 sub-step(s)] max |x - x_lti| = " << dev[k].x << " m ("
              << dev[k].x / tiny.norm() << " of the step), max |u - u_lti| = " << dev[k].u
              << " m/s^2 (" << dev[k].u / maxUAbs(ltiTiny) << " of peak |u|)\n";
  }
  EXPECT_LT(dev[0].x, 2e-6 * tiny.norm());
  EXPECT_LT(dev[0].u, 2e-5 * maxUAbs(ltiTiny));
  // The residual is the integrator's: 4th order, so 4 sub-steps cut it by far more than 10x.
  EXPECT_LT(dev[1].x, dev[0].x / 10);

  // The 1 mm step: the second-order nonlinear term is now the larger one.
  const Response lti = runLti(L, kX0, constantRef(kX0 + kStep, kStepSamples));
  ModelPlant plant(FiveBar(p.robot), PlantSettings{p.plant.T_el, 1});
  const Deviation big = compare(runStep(p, plant, kX0, kX0 + kStep, kStepSamples), lti);
  std::cout << "[model 1 mm step] max |x - x_lti| = " << big.x << " m (" << big.x / kStep.norm()
            << " of the step), max |u - u_lti| = " << big.u << " m/s^2\n";
  EXPECT_LT(big.x, 1e-4 * kStep.norm());
  EXPECT_LT(big.u, 1e-3 * maxUAbs(lti));

  // A controller whose model differs from the plant is not the cascade any more (the test can
  // tell): a 0.5 kg payload the controller does not know.
  p.plant.mismatch.payload = 0.5;
  ModelPlant heavy(FiveBar(plantRobot(p)), PlantSettings{p.plant.T_el, 1});
  const Deviation off = compare(runStep(p, heavy, kX0, kX0 + kStep, kStepSamples), lti);
  EXPECT_GT(off.x, 20 * big.x);
}

/// A smooth small motion: a 4 mm line with a quintic profile, then rest.
ParamSet smallMotion(PlantType plant) {
  return customParams(kX0, {rest(0.01), line(kX0 + Vec2(4e-3, 2e-3), 2.0), rest(0.05)},
                      AwMode::Linear, plant);
}

Response fromTrace(const Trace& tr) {
  Response r;
  for (const auto& row : tr.rows) {
    r.x.emplace_back(row[kX], row[kY]);
    r.u.emplace_back(row[kUx], row[kUy]);
  }
  return r;
}
std::vector<std::array<Vec2, 3>> refsFromTrace(const Trace& tr) {
  std::vector<std::array<Vec2, 3>> refs;
  for (const auto& row : tr.rows)
    refs.push_back({Vec2(row[kXref], row[kYref]), Vec2(row[kVxRef], row[kVyRef]),
                    Vec2(row[kAxRef], row[kAyRef])});
  return refs;
}

TEST(CascadeLinear, SmoothReferenceThroughSimulationIsTheDiscreteCascade) {
  for (const PlantType plant : {PlantType::Ideal, PlantType::Model}) {
    const ParamSet p = smallMotion(plant);
    const RunResult r = simulate(p);
    ASSERT_FALSE(r.metrics.diverged) << r.metrics.reason;
    const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
    const Response lti =
        runLti(buildAxisLoop(d, p.controller.Ts, p.plant.T_el), kX0, refsFromTrace(r.trace));
    const Deviation dev = compare(fromTrace(r.trace), lti);
    // Tracking error of the LTI loop itself: the measure of "excursion" the bounds refer to.
    double track = 0;
    for (size_t i = 0; i < lti.x.size(); ++i)
      track =
          std::max(track, (lti.x[i] - Vec2(r.trace.rows[i][kXref], r.trace.rows[i][kYref])).norm());
    std::cout << "[" << plant << " smooth] max |x - x_lti| = " << dev.x
              << " m, max |u - u_lti| = " << dev.u << " m/s^2 (LTI tracking error " << track
              << " m, peak |u| " << maxUAbs(lti) << ")\n";
    ASSERT_GT(track, 0);
    if (plant == PlantType::Ideal) {
      EXPECT_LT(dev.x, 1e-9 * 4.5e-3);
      EXPECT_LT(dev.u, 1e-9 * maxUAbs(lti));
    } else {
      EXPECT_LT(dev.x, 2e-6 * 4.5e-3);
      EXPECT_LT(dev.u, 1e-3 * maxUAbs(lti));
    }
  }
}

}  // namespace
}  // namespace fivebar
