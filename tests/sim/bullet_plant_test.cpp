// BulletPlant: the FIVEBAR as a Bullet multibody, checked against the analytic discrete-mass
// model (FiveBar, eq. 4-8) and ModelPlant (eq. 5a + inverter lag, RK4).

#include "core/sim/bullet_plant.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/sim/model_plant.hpp"

namespace fivebar {
namespace {

constexpr double kTs = 0.25e-3;  // controller sample time: 4 kHz
const Vec2 kStart(0.0, 0.35);    // a central pose of the default robot (m)

/// The torque that moves the nominal robot along a straight line E0 -> E0 + D in time T with a
/// quintic (C2) profile: inverse dynamics of eq. (5a), tau = M_q qdd + C_q qd + eta_q, evaluated
/// at the middle of sample k and held over the sample (zero-order hold, as a controller would).
PlantCommand moveTorque(const FiveBar& robot, const Vec2& E0, const Vec2& D, double T, int k) {
  const double u = (k + 0.5) * kTs / T;
  PlantCommand cmd;
  if (u >= 1) {  // at rest at the end: hold against gravity
    cmd.tau = robot.gravityVector(robot.checkedKinematics(robot.inverse(E0 + D)));
    return cmd;
  }
  const double s = u * u * u * (10 - 15 * u + 6 * u * u);
  const double sd = 30 * u * u * (1 - u) * (1 - u) / T;
  const double sdd = 60 * u * (1 - u) * (1 - 2 * u) / (T * T);
  const Kinematics kin = robot.checkedKinematics(robot.inverse(E0 + s * D));
  const Vec2 qd = kin.Jinv * (sd * D);
  const Vec2 qdd = kin.Jinv * (sdd * D - robot.accelerationBias(kin, qd));
  cmd.tau = robot.massMatrix(kin) * qdd + robot.coriolisVector(kin, qd) + robot.gravityVector(kin);
  return cmd;
}

/// Kinetic energy of eq. (4) from what the plant reports (motor angles and rates only).
double kineticEnergy(const FiveBar& robot, const PlantOutput& out) {
  Kinematics k;
  EXPECT_TRUE(robot.kinematics(out.q, k));
  return robot.kineticEnergy(k, out.qd);
}

/// The joint-space mass matrix the Bullet bodies have at q: from rest (no velocity terms) and
/// without gravity, one Bullet step with a unit torque on motor j gives qd = h M_q^-1 e_j. The
/// inverter starts at the commanded torque, so the torque over the step is exactly e_j.
Mat2 identifiedMassMatrix(BulletPlant& plant, const Vec2& q) {
  Mat2 Minv;
  for (int j = 0; j < 2; ++j) {
    PlantCommand cmd;
    cmd.tau[j] = 1.0;
    plant.setState(q, Vec2::Zero(), cmd.tau);
    plant.step(cmd, kTs);
    EXPECT_TRUE(plant.output().ok) << plant.output().error;
    Minv.col(j) = plant.output().qd / kTs;
  }
  return Minv.inverse();
}

double relativeError(const Mat2& a, const Mat2& b) {
  return (a - b).norm() / b.norm();
}

// ---- state -------------------------------------------------------------------------------------

TEST(BulletPlant, ResetIsAtRestAtTheInverseKinematicsPose) {
  const FiveBar robot;
  BulletPlant plant(robot, PlantSettings{});
  EXPECT_EQ(plant.name(), "bullet");
  EXPECT_TRUE(plant.takesTorque());
  for (const Vec2& E : {kStart, Vec2(0.12, 0.28), Vec2(-0.08, 0.42)}) {
    plant.reset(E);
    const PlantOutput& out = plant.output();
    ASSERT_TRUE(out.ok) << out.error;
    const Vec2 q = robot.inverse(E);
    EXPECT_NEAR(out.q[0], q[0], 1e-15);
    EXPECT_NEAR(out.q[1], q[1], 1e-15);
    EXPECT_EQ(out.qd, Vec2::Zero());
    EXPECT_EQ(out.tau, Vec2::Zero());
    EXPECT_LT((out.x - E).norm(), 1e-12);  // the tip of rod 0 from Bullet's link frames
    EXPECT_EQ(out.xd, Vec2::Zero());
    EXPECT_LT(out.loop_gap, 1e-12);
    const Vec2 passive = robot.passiveAngles(q) - q;
    EXPECT_NEAR(std::remainder(plant.passiveAngles()[0] - passive[0], 2 * std::numbers::pi), 0,
                1e-12);
    EXPECT_NEAR(std::remainder(plant.passiveAngles()[1] - passive[1], 2 * std::numbers::pi), 0,
                1e-12);
  }
}

TEST(BulletPlant, SetStateGivesTheKinematicallyConsistentVelocities) {
  const FiveBar robot;
  BulletPlant plant(robot, PlantSettings{});
  const Vec2 q = robot.inverse(Vec2(0.05, 0.3)), qd(1.3, -0.6), tau(0.2, -0.4);
  plant.setState(q, qd, tau);
  const PlantOutput& out = plant.output();
  ASSERT_TRUE(out.ok) << out.error;
  const Kinematics k = robot.checkedKinematics(q);
  EXPECT_EQ(out.q, q);
  EXPECT_EQ(out.qd, qd);
  EXPECT_EQ(out.tau, tau);
  EXPECT_LT((out.x - k.E).norm(), 1e-12);
  EXPECT_LT((out.xd - k.J * qd).norm(), 1e-12);  // Bullet's frames and rates give eq. (1)'s J qd
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(plant.passiveRates()[i], (robot.passiveJacobian(k, i) * qd)(0) - qd[i], 1e-12);
  EXPECT_LT(out.loop_gap, 1e-12);
}

// ---- the inverter ------------------------------------------------------------------------------

TEST(BulletPlant, InverterLagAndTorqueLimitAsModelPlant) {
  const FiveBar robot;  // tau_max = 20 N m
  PlantSettings set;    // T_el = 1 ms
  BulletPlant bullet(robot, set);
  ModelPlant model(robot, set);
  bullet.reset(kStart);
  model.reset(kStart);
  PlantCommand cmd;
  cmd.tau = Vec2(100.0, -5.0);  // motor 0 beyond its limit: the inverter gets 20 N m
  const double T = set.T_el;
  for (int k = 1; k <= 4; ++k) {
    bullet.step(cmd, kTs);
    model.step(cmd, kTs);
    const double f = 1 - std::exp(-k * kTs / T);  // exact first-order step response
    EXPECT_NEAR(bullet.output().tau[0], 20.0 * f, 1e-12);
    EXPECT_NEAR(bullet.output().tau[1], -5.0 * f, 1e-12);
    // ModelPlant integrates the same lag with RK4: per step off by (Ts/T)^5 / 120 of the way.
    const double rk4 = 20.0 * k * std::pow(kTs / T, 5) / 120;
    EXPECT_NEAR(bullet.output().tau[0], model.output().tau[0], rk4);
    EXPECT_NEAR(bullet.output().tau[1], model.output().tau[1], rk4);
  }
  // Without lag the inverter output is the limited command at once.
  set.T_el = 0;
  BulletPlant direct(robot, set);
  direct.reset(kStart);
  direct.step(cmd, kTs);
  EXPECT_EQ(direct.output().tau, Vec2(20.0, -5.0));
}

// ---- agreement with the analytic model ---------------------------------------------------------

// The same open-loop torque sequence from the same state: a 10 cm move in 0.5 s (peak 2.3 m/s^2).
// The two integrators differ: ModelPlant is RK4 (4 sub-steps: its own error is negligible),
// Bullet is semi-implicit Euler, first order. Measured at 4 kHz: at most 4.7e-5 m apart, with
// and without gravity, halving at 8 kHz (2.4e-5 m); the loop gap stays below 1.1e-8 m.
TEST(BulletPlant, OpenLoopPathAgreesWithModelPlant) {
  for (const Vec2& g : {Vec2(0.0, 0.0), Vec2(0.0, -9.81)}) {
    SCOPED_TRACE("gravity y = " + std::to_string(g.y()));
    RobotParams p;
    p.gravity = g;  // vertical set-up: eta_q of eq. (4) in both plants and in the torques
    const FiveBar robot(p);
    PlantSettings model_set;
    model_set.substeps = 4;
    for (const int substeps : {1, 2}) {
      PlantSettings bullet_set;
      bullet_set.substeps = substeps;
      BulletPlant bullet(robot, bullet_set);
      ModelPlant model(robot, model_set);
      // At rest at kStart, the inverter already holding the robot against gravity.
      const Vec2 q0 = robot.inverse(kStart);
      const Vec2 hold = robot.gravityVector(robot.checkedKinematics(q0));
      bullet.setState(q0, Vec2::Zero(), hold);
      model.setState(q0, Vec2::Zero(), hold);
      const Vec2 D(0.08, -0.06);
      const double T = 0.5;
      double max_diff = 0, max_gap = 0;
      for (int k = 0; k < static_cast<int>(T / kTs); ++k) {
        const PlantCommand cmd = moveTorque(robot, kStart, D, T, k);
        bullet.step(cmd, kTs);
        model.step(cmd, kTs);
        ASSERT_TRUE(bullet.output().ok) << bullet.output().error;
        ASSERT_TRUE(model.output().ok) << model.output().error;
        max_diff = std::max(max_diff, (bullet.output().x - model.output().x).norm());
        max_gap = std::max(max_gap, bullet.output().loop_gap);
      }
      // The motion really happened: the model ends near the end of the line.
      EXPECT_LT((model.output().x - (kStart + D)).norm(), 1e-4);
      EXPECT_LT(max_diff, substeps == 1 ? 1e-4 : 5e-5) << "substeps " << substeps;
      EXPECT_LE(max_gap, 1e-6);
    }
  }
}

// Zero torque, an initial velocity, no friction, no gravity: the kinetic energy of eq. (4) is a
// constant of the motion. Bullet's semi-implicit Euler step followed by the velocity-level
// loop-closure impulse projects out, in every step, the part of the velocity that would open the
// loop: an O(h^2) loss per step, so the energy decreases steadily, by O(h) over a fixed time.
// Measured over 0.5 s from 0.37 m/s at E (E travels 19 cm): -1.04e-4 relative at 4 kHz, -5.2e-5
// at 8 kHz, after a transient gain of 2.4e-7 in the first step (that step's own truncation
// error: the velocity is projected at q_0, the energy taken at q_1). The test requires a loss
// below 2e-4, no gain beyond 1e-6, and first order in h.
TEST(BulletPlant, KineticEnergyIsConservedUpToTheIntegrator) {
  const FiveBar robot;
  const Vec2 q0 = robot.inverse(kStart), qd0(1.0, -0.7);
  std::vector<double> drift;
  for (const int substeps : {1, 2}) {
    PlantSettings set;
    set.substeps = substeps;
    BulletPlant plant(robot, set);
    plant.setState(q0, qd0);
    const double E0 = kineticEnergy(robot, plant.output());
    double worst = 0, max_gap = 0;
    for (int k = 0; k < static_cast<int>(0.5 / kTs); ++k) {
      plant.step(PlantCommand{}, kTs);
      ASSERT_TRUE(plant.output().ok) << plant.output().error;
      const double d = (kineticEnergy(robot, plant.output()) - E0) / E0;
      EXPECT_LT(d, 1e-6) << "energy gained at sample " << k;
      worst = std::min(worst, d);
      max_gap = std::max(max_gap, plant.output().loop_gap);
    }
    EXPECT_GT((plant.output().x - kStart).norm(), 0.1);  // it moved
    EXPECT_LE(max_gap, 1e-6);
    drift.push_back(worst);
  }
  EXPECT_GT(drift[0], -2e-4);
  EXPECT_LT(drift[0], 0);
  const double order_ratio = drift[1] / drift[0];  // 0.5 for a first-order loss
  EXPECT_GT(order_ratio, 0.4);
  EXPECT_LT(order_ratio, 0.6);
}

// The Bullet bodies reproduce the discrete-mass model: the joint-space mass matrix identified
// from Bullet's accelerations equals FiveBar::massMatrix (eq. 5b). Measured: 4e-11 to 1.5e-10
// relative with the default solver settings (what is left is the solver's tolerance).
TEST(BulletPlant, MassMatrixEqualsTheDiscreteMassModel) {
  const FiveBar robot;
  BulletPlant plant(robot, PlantSettings{});
  for (const Vec2& E : {kStart, Vec2(0.12, 0.28), Vec2(-0.1, 0.42), Vec2(0.04, 0.22)}) {
    SCOPED_TRACE("E = (" + std::to_string(E.x()) + ", " + std::to_string(E.y()) + ")");
    ASSERT_TRUE(robot.poseOk(E));
    const Vec2 q = robot.inverse(E);
    const Mat2 M = robot.massMatrix(robot.checkedKinematics(q));
    EXPECT_LT(relativeError(identifiedMassMatrix(plant, q), M), 1e-6);
  }
}

// Masses off the link ends, unequal legs, and every mass error: the Bullet bodies then equal the
// point-mass model of the real robot, built here by hand from the definitions of BulletSettings.
TEST(BulletPlant, MismatchedBodiesEqualTheirPointMassModel) {
  RobotParams nominal;
  nominal.crank = {0.24, 0.26};
  nominal.rod = {0.34, 0.36};
  nominal.I_m = 3e-4;
  nominal.masses = {
      {"c0a", Body::Crank, 0, 0.4, 0.30},        {"c0b", Body::Crank, 0, 1.0, 0.10},
      {"c1", Body::Crank, 1, 0.6, 0.25},         {"r0a", Body::Rod, 0, 0.3, 0.05},
      {"r0b", Body::Rod, 0, 0.7, 0.04},          {"r1", Body::Rod, 1, 0.5, 0.08},
      {"tool", Body::EndEffector, 0, 1.0, 0.15},
  };
  BulletSettings mismatch;
  mismatch.crank_mass_error = 0.1;
  mismatch.rod_mass_error = -0.2;
  mismatch.rotor_inertia_error = 0.5;
  mismatch.payload = 0.3;

  RobotParams real = nominal;
  for (PointMass& pm : real.masses) {
    if (pm.body == Body::Crank) pm.m *= 1.1;
    if (pm.body == Body::Rod) pm.m *= 0.8;
  }
  real.masses.push_back({"payload", Body::EndEffector, 0, 1.0, 0.3});
  real.I_m *= 1.5;

  const FiveBar nominal_robot(nominal), real_robot(real);
  BulletPlant plant(nominal_robot, PlantSettings{}, mismatch);
  BulletPlant exact(nominal_robot, PlantSettings{});
  for (const Vec2& E : {kStart, Vec2(0.1, 0.3)}) {
    const Vec2 q = nominal_robot.inverse(E);
    const Mat2 M_real = real_robot.massMatrix(real_robot.checkedKinematics(q));
    const Mat2 M_nominal = nominal_robot.massMatrix(nominal_robot.checkedKinematics(q));
    EXPECT_LT(relativeError(identifiedMassMatrix(plant, q), M_real), 1e-6);
    EXPECT_LT(relativeError(identifiedMassMatrix(exact, q), M_nominal), 1e-6);
    EXPECT_GT(relativeError(M_real, M_nominal), 0.1);  // the mismatch is not negligible
  }
}

// ---- friction and payload ----------------------------------------------------------------------

// Coasting with friction on every joint: the kinetic energy lost equals the work of the friction
// law, -integral of sum_i (viscous v_i^2 + coulomb v_i tanh(v_i / v_eps)) dt over the motor rates
// and the passive (relative) rates, to within the integrator's own loss (1e-4 of the energy, see
// above) and the sampling of the power (first order in h).
TEST(BulletPlant, FrictionDissipatesWhatItsLawSays) {
  const FiveBar robot;
  BulletSettings fr;
  fr.motor_viscous = 0.01;
  fr.motor_coulomb = 0.004;
  fr.passive_viscous = 0.004;
  fr.passive_coulomb = 0.002;
  fr.coulomb_velocity = 0.05;
  BulletPlant plant(robot, PlantSettings{}, fr);
  plant.setState(robot.inverse(kStart), Vec2(1.0, -0.7));
  const auto power = [&](const PlantOutput& out, const Vec2& pd) {
    double P = 0;
    for (int i = 0; i < 2; ++i) {
      const double v = out.qd[i], w = pd[i];
      P += fr.motor_viscous * v * v + fr.motor_coulomb * v * std::tanh(v / fr.coulomb_velocity);
      P += fr.passive_viscous * w * w + fr.passive_coulomb * w * std::tanh(w / fr.coulomb_velocity);
    }
    return P;
  };
  const double E0 = kineticEnergy(robot, plant.output());
  double work = 0;
  double P_prev = power(plant.output(), plant.passiveRates());
  for (int k = 0; k < static_cast<int>(0.4 / kTs); ++k) {
    plant.step(PlantCommand{}, kTs);
    ASSERT_TRUE(plant.output().ok) << plant.output().error;
    const double P = power(plant.output(), plant.passiveRates());
    work += 0.5 * (P_prev + P) * kTs;
    P_prev = P;
  }
  const double E1 = kineticEnergy(robot, plant.output());
  EXPECT_GT(work, 0.1 * E0);  // friction matters here
  EXPECT_NEAR(E0 - E1, work, 2e-4 * E0 + 0.01 * work);
}

TEST(BulletPlant, FrictionSlowsTheOpenLoopMotion) {
  const FiveBar robot;
  BulletSettings fr;
  fr.motor_viscous = 0.02;
  fr.motor_coulomb = 0.01;
  fr.passive_viscous = 0.005;
  fr.passive_coulomb = 0.005;
  BulletPlant free_plant(robot, PlantSettings{});
  BulletPlant rubbing(robot, PlantSettings{}, fr);
  free_plant.reset(kStart);
  rubbing.reset(kStart);
  const Vec2 D(0.08, -0.06);
  for (int k = 0; k < static_cast<int>(0.25 / kTs); ++k) {  // the accelerating half of the move
    const PlantCommand cmd = moveTorque(robot, kStart, D, 0.5, k);
    free_plant.step(cmd, kTs);
    rubbing.step(cmd, kTs);
    ASSERT_TRUE(rubbing.output().ok) << rubbing.output().error;
  }
  const double E_free = kineticEnergy(robot, free_plant.output());
  const double E_rub = kineticEnergy(robot, rubbing.output());
  EXPECT_LT(E_rub, 0.9 * E_free);
  EXPECT_LT((rubbing.output().x - kStart).norm(), (free_plant.output().x - kStart).norm());
}

TEST(BulletPlant, PayloadReducesTheAcceleration) {
  const FiveBar robot;
  BulletSettings heavy;
  heavy.payload = 0.5;
  BulletPlant plain(robot, PlantSettings{});
  BulletPlant loaded(robot, PlantSettings{}, heavy);
  const Vec2 q = robot.inverse(kStart);
  PlantCommand cmd;
  cmd.tau = Vec2(0.3, -0.2);
  plain.setState(q, Vec2::Zero(), cmd.tau);
  loaded.setState(q, Vec2::Zero(), cmd.tau);
  plain.step(cmd, kTs);
  loaded.step(cmd, kTs);
  // From rest, one sample: xd = Ts xdd.
  const Vec2 a_plain = plain.output().xd / kTs, a_loaded = loaded.output().xd / kTs;
  EXPECT_LT(a_loaded.norm(), 0.8 * a_plain.norm());
  // And it is what the analytic model with 0.5 kg more at E says: xdd = J M_q^-1 tau.
  RobotParams p;
  p.masses.push_back({"payload", Body::EndEffector, 0, 1.0, 0.5});
  const FiveBar with_payload(p);
  const Kinematics k = with_payload.checkedKinematics(q);
  const Vec2 expected = k.J * with_payload.forwardDynamics(k, Vec2::Zero(), cmd.tau);
  EXPECT_LT((a_loaded - expected).norm(), 1e-6 * expected.norm());
}

// ---- settings and failures ---------------------------------------------------------------------

TEST(BulletPlant, BadSettingsNameTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    std::string field;
    BulletSettings b;
    PlantSettings p;
  };
  std::vector<Case> cases;
  const auto add = [&](const std::string& field, auto&& edit) {
    Case c{field, {}, {}};
    edit(c.b, c.p);
    cases.push_back(c);
  };
  add("bullet.motor_viscous", [](BulletSettings& b, PlantSettings&) { b.motor_viscous = -0.1; });
  add("bullet.motor_coulomb", [](BulletSettings& b, PlantSettings&) { b.motor_coulomb = -1e-3; });
  add("bullet.passive_viscous",
      [&](BulletSettings& b, PlantSettings&) { b.passive_viscous = nan; });
  add("bullet.passive_coulomb", [](BulletSettings& b, PlantSettings&) { b.passive_coulomb = -2; });
  add("bullet.coulomb_velocity", [](BulletSettings& b, PlantSettings&) { b.coulomb_velocity = 0; });
  add("bullet.payload", [&](BulletSettings& b, PlantSettings&) { b.payload = nan; });
  add("bullet.payload", [](BulletSettings& b, PlantSettings&) { b.payload = -0.1; });
  add("bullet.crank_mass_error",
      [](BulletSettings& b, PlantSettings&) { b.crank_mass_error = -1; });
  add("bullet.rod_mass_error", [&](BulletSettings& b, PlantSettings&) { b.rod_mass_error = nan; });
  add("bullet.rotor_inertia_error",
      [](BulletSettings& b, PlantSettings&) { b.rotor_inertia_error = -1.5; });
  add("bullet.solver_iterations",
      [](BulletSettings& b, PlantSettings&) { b.solver_iterations = 0; });
  add("bullet.erp", [](BulletSettings& b, PlantSettings&) { b.erp = 1.5; });
  add("plant.T_el", [](BulletSettings&, PlantSettings& p) { p.T_el = -1e-3; });
  add("plant.substeps", [](BulletSettings&, PlantSettings& p) { p.substeps = 0; });
  for (const Case& c : cases) {
    try {
      BulletPlant plant(FiveBar{}, c.p, c.b);
      ADD_FAILURE() << "no error for " << c.field;
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), c.field);
      EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos) << e.what();
    }
  }
  BulletPlant plant(FiveBar{}, PlantSettings{});
  EXPECT_THROW(plant.step(PlantCommand{}, 0.0), ParamError);
  EXPECT_THROW(plant.reset(Vec2(0.0, 0.7)), KinematicsError);  // out of reach
}

// A solver starved of iterations, without position correction, at 3.7 m/s: the loop opens, and
// the plant says so (with the gap) and stops.
TEST(BulletPlant, LoopComingApartIsReported) {
  const FiveBar robot;
  BulletSettings starved;
  starved.solver_iterations = 1;
  starved.erp = 0;
  BulletPlant plant(robot, PlantSettings{}, starved);
  plant.setState(robot.inverse(kStart), Vec2(10.0, -7.0));
  int k = 0;
  for (; k < 4000 && plant.output().ok; ++k) plant.step(PlantCommand{}, kTs);
  const PlantOutput out = plant.output();
  ASSERT_FALSE(out.ok);
  EXPECT_GT(out.loop_gap, kBulletMaxLoopGap);
  EXPECT_NE(out.error.find("loop"), std::string::npos) << out.error;
  EXPECT_NE(out.error.find(" m apart"), std::string::npos) << out.error;
  plant.step(PlantCommand{}, kTs);  // a plant that left its domain stays where it stopped
  EXPECT_EQ(plant.output().q, out.q);
  EXPECT_EQ(plant.output().x, out.x);
}

}  // namespace
}  // namespace fivebar
