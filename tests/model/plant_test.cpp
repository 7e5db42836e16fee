// Properties of the plants built on the model: ModelPlant conserves energy without input,
// balances power under a torque (the work of a constant torque is tau . dq), and IdealPlant's
// exact zero-order-hold step equals a fine RK4 integration of T x''' + x'' = u (eq. 10).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <string>

#include "core/sim/model_plant.hpp"
#include "model_test_support.hpp"

namespace fivebar::test {
namespace {

constexpr double kTs = 0.25e-3;  // controller sample time: 4 kHz
constexpr int kOneSecond = 4000;

double kinetic(const FiveBar& robot, const PlantOutput& o) {
  return robot.kineticEnergy(kin(robot, o.q), o.qd);
}
double potential(const FiveBar& robot, const PlantOutput& o) {
  return robot.potentialEnergy(kin(robot, o.q));
}

struct Coast {
  double max_drift = 0;  ///< max |H(t) - H(0)| (J)
  double max_T = 0;      ///< max kinetic energy on the way (J)
  double min_T = 0;      ///< min kinetic energy on the way (J)
  double travel = 0;     ///< max |E(t) - E(0)| (m)
  double min_sing = 1;   ///< smallest singularity measure met
};

/// Steps `plant` for n samples with a zero torque command, tracking H = T + V.
Coast coast(ModelPlant& plant, int n) {
  const FiveBar& robot = plant.robot();
  const PlantOutput start = plant.output();
  const double H0 = kinetic(robot, start) + potential(robot, start);
  Coast r;
  r.max_T = r.min_T = kinetic(robot, start);
  for (int i = 0; i < n; ++i) {
    plant.step(PlantCommand{}, kTs);
    const PlantOutput& o = plant.output();
    if (!o.ok) {
      ADD_FAILURE() << "plant stopped at sample " << i << ": " << o.error;
      break;
    }
    const double T = kinetic(robot, o);
    r.max_drift = std::max(r.max_drift, std::abs(T + potential(robot, o) - H0));
    r.max_T = std::max(r.max_T, T);
    r.min_T = std::min(r.min_T, T);
    r.travel = std::max(r.travel, (o.x - start.x).norm());
    const SingularityMeasure s = robot.singularity(o.q);
    r.min_sing = std::min({r.min_sing, s.leg_sin[0], s.leg_sin[1], s.rod_sin});
    EXPECT_EQ(o.tau, Vec2::Zero());  // the inverter stays at zero torque
  }
  return r;
}

TEST(ModelPlant, ConservesKineticEnergyWithoutTorqueOrGravity) {
  // Free motion of the mechanism at 4 kHz, RK4, one sub-step: T = 1/2 qd^T M_q qd is the only
  // energy, and it is exchanged between the joints (M_q varies) but conserved in total.
  const FiveBar robot;
  const struct {
    Vec2 E, qd;
  } starts[] = {{Vec2(0.0, 0.35), Vec2(2.0, 1.0)},
                {Vec2(0.0, 0.30), Vec2(3.0, 3.0)},
                {Vec2(0.1, 0.35), Vec2(4.0, 2.0)},
                {Vec2(0.0, 0.25), Vec2(5.0, 0.0)}};
  Worst w("kinetic energy drift over 1 s / T(0)", 1e-8);
  for (const auto& st : starts) {
    ModelPlant plant(robot, PlantSettings{});
    plant.setState(robot.inverse(st.E), st.qd);
    const double T0 = kinetic(robot, plant.output());
    const Coast r = coast(plant, kOneSecond);
    std::printf(
        "[ measured ] free motion from %s: travel %.3f m, T in [%.4g, %.4g] J, closest singularity "
        "%.3g\n",
        str(st.E).c_str(), r.travel, r.min_T, r.max_T, r.min_sing);
    EXPECT_GT(r.travel, 0.05);  // the test moves the mechanism through its workspace
    w.add(r.max_drift / T0, str(st.E));
  }
}

TEST(ModelPlant, ConservesKineticPlusPotentialEnergyUnderGravity) {
  // Vertical setup, gravity (0, -9.81). With the default modes (E above the base) the unpowered
  // robot falls into a rod singularity within a second, so the test hangs it: the mirror image of
  // the default (assembly -1, working (-1, +1): E below the base, elbows outward). It swings
  // about its rest pose, E = (0, -0.590), exchanging T and V; near that pose the legs are almost
  // stretched, and the swings pass close to (not through) leg singularities, which the joint-space
  // dynamics does not mind. The drift is measured against the energy exchanged, max T (the zero
  // of V is arbitrary).
  RobotParams p;
  p.gravity = Vec2(0.0, -9.81);
  p.assembly_mode = -1;
  p.working_mode = {-1, +1};
  const FiveBar robot(p);
  const struct {
    Vec2 E, qd;
  } starts[] = {{Vec2(0.045, -0.578), Vec2::Zero()}, {Vec2(0.0, -0.59), Vec2(2.0, 2.0)}};
  Worst w("T + V drift over 1 s / max T (hanging, gravity)", 1e-8);
  for (const auto& st : starts) {
    ModelPlant plant(robot, PlantSettings{});
    plant.setState(robot.inverse(st.E), st.qd);
    const Coast r = coast(plant, kOneSecond);
    std::printf(
        "[ measured ] swing from %s: travel %.3f m, T in [%.4g, %.4g] J, closest singularity %.3g, "
        "|dH| %.3g J\n",
        str(st.E).c_str(), r.travel, r.min_T, r.max_T, r.min_sing, r.max_drift);
    EXPECT_GT(r.max_T, 0.05);  // a real swing: energy exchanged between T and V
    EXPECT_GT(r.travel, 0.03);
    w.add(r.max_drift / r.max_T, str(st.E));
  }
}

TEST(ModelPlant, PowerBalanceUnderTorque) {
  const FiveBar robot;
  // (1) Pointwise: along qdd = forwardDynamics(q, qd, tau), d(T + V)/dt = tau . qd, with the
  // derivative by central differences of T + V along (q + t qd, qd + t qdd); horizontal and
  // vertical. dT/dt is the sum of qd . M qdd and 1/2 qd . Mdot qd, which largely cancel at high
  // speed (the Coriolis power is zero), so the error is measured against their size.
  RobotParams pv;
  pv.gravity = Vec2(0.0, -9.81);
  for (const FiveBar& r : {robot, FiveBar(pv)}) {
    const auto states = randomStates(r, 400, 0.1, 8.0);
    Worst w(r.params().gravity.isZero() ? "dT/dt by differences vs tau . qd (relative to its terms)"
                                        : "d(T+V)/dt by differences vs tau . qd, gravity (same)",
            1e-6);
    for (const State& s : states) {
      const Kinematics k = kin(r, s.q);
      const Vec2 qdd = r.forwardDynamics(k, s.qd, s.tau);
      const auto H = [&](double t) {
        const Kinematics kt = kin(r, s.q + t * s.qd);
        return r.kineticEnergy(kt, s.qd + t * qdd) + r.potentialEnergy(kt);
      };
      const double h = kFdStep;
      const double dHdt = (H(h) - H(-h)) / (2 * h);
      const auto dM = r.massMatrixDerivative(k);
      const Mat2 Mdot = dM[0] * s.qd[0] + dM[1] * s.qd[1];
      const double scale = std::abs(s.qd.dot(r.massMatrix(k) * qdd)) +
                           0.5 * std::abs(s.qd.dot(Mdot * s.qd)) +
                           std::abs(s.qd.dot(r.gravityVector(k))) + std::abs(s.tau.dot(s.qd));
      w.add(std::abs(dHdt - s.tau.dot(s.qd)) / scale, str(s.q));
    }
  }
  // (2) Integrated, in the plant: hold the inverter at a constant tau (it starts there and is
  // commanded there, T_el huge), then the work done is tau . (q(t) - q(0)):
  //   T(t) - T(0) = tau . (q(t) - q(0)).
  {
    PlantSettings set;
    set.T_el = 1e9;
    const Vec2 tau(0.05, -0.04);  // N m: changes T several fold in 0.3 s
    ModelPlant plant(robot, set);
    plant.setState(robot.inverse(Vec2(0.0, 0.3)), Vec2(0.5, -0.5), tau);
    const PlantOutput start = plant.output();
    const double T0 = kinetic(robot, start);
    PlantCommand cmd;
    cmd.tau = tau;
    Worst w("|T(t) - T(0) - tau . (q(t) - q(0))| / max |work|", 1e-8);
    double max_work = 0, max_err = 0;
    for (int i = 0; i < kOneSecond * 3 / 10; ++i) {
      plant.step(cmd, kTs);
      const PlantOutput& o = plant.output();
      ASSERT_TRUE(o.ok) << o.error;
      EXPECT_EQ(o.tau, tau);
      const double work = tau.dot(o.q - start.q);
      max_work = std::max(max_work, std::abs(work));
      max_err = std::max(max_err, std::abs(kinetic(robot, o) - T0 - work));
    }
    std::printf("[ measured ] constant torque: max work %.4g J, max |dT - W| %.3g J\n", max_work,
                max_err);
    EXPECT_GT(max_work, T0);  // the torque did change the energy
    w.add(max_err / max_work);
  }
}

TEST(ModelPlant, SubStepsAreShorterSteps) {
  // One sample of Ts with n RK4 sub-steps is n samples of Ts/n with one sub-step each (the
  // command is held either way), under gravity, a moving state and the inverter lag at work.
  RobotParams p;
  p.gravity = Vec2(0.0, -9.81);
  const FiveBar robot(p);
  const int n = 4;
  ModelPlant coarse(robot, PlantSettings{1e-3, n}), fine(robot, PlantSettings{1e-3, 1});
  const Vec2 q0 = robot.inverse(Vec2(0.02, 0.33)), qd0(2.0, -1.5), tau0(0.3, -0.2);
  coarse.setState(q0, qd0, tau0);
  fine.setState(q0, qd0, tau0);
  Worst w("n sub-steps vs n steps of Ts/n: max state difference", 1e-12);
  for (int i = 0; i < 200; ++i) {
    PlantCommand cmd;
    cmd.tau = Vec2(0.5 * std::sin(0.05 * i), -0.4 + 0.01 * i);  // N m, changes every sample
    coarse.step(cmd, 4 * kTs);
    for (int j = 0; j < n; ++j) fine.step(cmd, kTs);
    const PlantOutput &a = coarse.output(), &b = fine.output();
    ASSERT_TRUE(a.ok && b.ok) << a.error << b.error;
    w.add(std::max({(a.q - b.q).norm(), (a.qd - b.qd).norm() / 10, (a.tau - b.tau).norm(),
                    (a.x - b.x).norm()}),
          "sample " + std::to_string(i));
  }
  EXPECT_GT((coarse.output().q - q0).norm(), 0.05);  // it moved
}

TEST(ModelPlant, InverterLagsBehindTheLimitedCommand) {
  // T_el taud = sat(tau_cmd, tau_max) - tau: a command beyond the limit drives the torque to
  // +-tau_max along 1 - exp(-t / T_el), whatever the mechanism does. RK4 at h / T_el = 1/4
  // reproduces exp(-h / T_el) to 1e-5 per step.
  const FiveBar robot;
  ModelPlant plant(robot, PlantSettings{});
  plant.setState(robot.inverse(Vec2(0.0, 0.3)), Vec2::Zero(), Vec2::Zero());
  PlantCommand cmd;
  cmd.tau = Vec2(100.0, -100.0);  // N m, five times the limit
  const auto& tmax = robot.params().tau_max;
  Worst w("inverter torque vs tau_max (1 - exp(-t/T_el)), / tau_max", 1e-4);
  for (int i = 1; i <= 8; ++i) {  // 2 ms: the mechanism accelerates but stays in the workspace
    plant.step(cmd, kTs);
    ASSERT_TRUE(plant.output().ok) << plant.output().error;
    const double f = 1 - std::exp(-i * kTs / 1e-3);
    w.add(std::abs(plant.output().tau[0] - tmax[0] * f) / tmax[0], "sample " + std::to_string(i));
    w.add(std::abs(plant.output().tau[1] + tmax[1] * f) / tmax[1], "sample " + std::to_string(i));
  }
}

TEST(IdealPlant, ExactStepEqualsFineRk4) {
  // eq. (10) per axis: T x''' + x'' = u, u held over each sample. Reference: RK4 on
  // (x, xd, xdd)' = (xd, xdd, (u - xdd) / T) with 400 sub-steps per sample.
  const FiveBar robot;
  PlantSettings set;  // T_el = 1 ms
  IdealPlant plant(robot, set);
  const Vec2 x0(0.02, 0.30), xd0(0.2, -0.1), xdd0(3.0, -2.0);
  plant.setState(x0, xd0, xdd0);
  std::array<Vec2, 3> y{x0, xd0, xdd0};
  const auto f = [&](const std::array<Vec2, 3>& s, const Vec2& u) {
    return std::array<Vec2, 3>{s[1], s[2], Vec2((u - s[2]) / set.T_el)};
  };
  const auto axpy = [](const std::array<Vec2, 3>& s, double c, const std::array<Vec2, 3>& d) {
    return std::array<Vec2, 3>{s[0] + c * d[0], s[1] + c * d[1], s[2] + c * d[2]};
  };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ua(-25.0, 25.0);  // the saturation limit (m/s^2)
  Worst wx("|x - x_rk4| / |x - x0| (relative displacement)", 1e-9);
  Worst wv("|xd - xd_rk4| / max(|xd|, 0.1 m/s)", 1e-10);
  Worst wa("|xdd - xdd_rk4| / 25 m/s^2", 1e-10);
  const int sub = 400;
  const double h = kTs / sub;
  Vec2 u(ua(rng), ua(rng));
  for (int i = 0; i < 400; ++i) {  // 0.1 s; a new command every 10 samples, otherwise held
    if (i % 10 == 0) u = Vec2(ua(rng), ua(rng));
    PlantCommand cmd;
    cmd.u = u;
    plant.step(cmd, kTs);
    for (int j = 0; j < sub; ++j) {
      const auto k1 = f(y, u), k2 = f(axpy(y, h / 2, k1), u), k3 = f(axpy(y, h / 2, k2), u),
                 k4 = f(axpy(y, h, k3), u);
      for (int c = 0; c < 3; ++c) y[c] += h / 6 * (k1[c] + 2 * k2[c] + 2 * k3[c] + k4[c]);
    }
    const PlantOutput& o = plant.output();
    ASSERT_TRUE(o.ok) << o.error;
    const std::string at = "sample " + std::to_string(i);
    wx.add((o.x - y[0]).norm() / std::max((y[0] - x0).norm(), 1e-3), at);
    wv.add((o.xd - y[1]).norm() / std::max(y[1].norm(), 0.1), at);
    wa.add((plant.acceleration() - y[2]).norm() / 25.0, at);
    // The encoders of the ideal plant are the inverse kinematics of its Cartesian state.
    const Kinematics k = kin(robot, o.q);
    EXPECT_LT((k.E - o.x).norm(), 1e-12) << at;
    EXPECT_LT((k.J * o.qd - o.xd).norm(), 1e-12 * std::max(1.0, o.xd.norm())) << at;
  }
}

}  // namespace
}  // namespace fivebar::test
