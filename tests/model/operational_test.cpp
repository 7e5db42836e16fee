// Properties of the operational-space dynamics (eq. 8): eq. (8a) reproduces eq. (5a), Gdot is
// the time derivative of G = J^-T, and eq. (7) still holds for M_x and C_x.

#include <gtest/gtest.h>

#include "model_test_support.hpp"

namespace fivebar::test {
namespace {

constexpr double kFdTol = 1e-6;  // see jacobian_test.cpp
constexpr int kSamples = 400;

FiveBar verticalRobot() {
  RobotParams p = mixedMassParams();
  p.gravity = Vec2(0.0, -9.81);
  return FiveBar(p);
}

TEST(Operational, Eq8aReproducesEq5a) {
  // qdd from eq. (5a) (forwardDynamics), xd = J qd, xdd = J qdd + Jdot qd; then
  // M_x xdd + C_x xd + eta_x = G tau (eq. 8a with f_ext = 0).
  const FiveBar robot = verticalRobot();
  const auto states = randomStates(robot, kSamples, 0.1, 10.0);
  Worst w("|M_x xdd + C_x xd + eta_x - G tau| / (|M_x xdd| + |G tau|)", 1e-12);
  Worst pw("power: |xd . G tau - qd . tau| / (|qd| |tau|)", 1e-13);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const Vec2 qdd = robot.forwardDynamics(k, s.qd, s.tau);
    const Vec2 xd = k.J * s.qd;
    const Vec2 xdd = k.J * qdd + robot.accelerationBias(k, s.qd);
    const FiveBar::Operational o = robot.operational(k, s.qd);
    const Mat2 G = FiveBar::G(k);
    const Vec2 res = o.M_x * xdd + o.C_x * xd + o.eta_x - G * s.tau;
    w.add(res.norm() / ((o.M_x * xdd).norm() + (G * s.tau).norm()), str(s.q));
    // f = G tau does the same work as tau.
    pw.add(std::abs(xd.dot(G * s.tau) - s.qd.dot(s.tau)) / (s.qd.norm() * s.tau.norm()), str(s.q));
    // eq. (8b): M_x = J^-T M_q J^-1 and eta_x = J^-T eta_q.
    const Mat2 M = robot.massMatrix(k);
    EXPECT_LT(relErr(o.M_x, Mat2(k.Jinv.transpose() * M * k.Jinv)), 1e-13);
    EXPECT_LT(relErr(o.eta_x, Vec2(k.Jinv.transpose() * robot.gravityVector(k))), 1e-13);
    EXPECT_LT(relErr(o.M_x, Mat2(o.M_x.transpose())), 1e-15);
  }
}

TEST(Operational, GdotIsTheTimeDerivativeOfG) {
  const FiveBar robot = verticalRobot();
  const auto states = randomStates(robot, kSamples, 0.15, 10.0);
  Worst w("Gdot vs differences of G = J^-T along qd (relative)", kFdTol);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const Mat2 Gfd =
        centralDiff([&](const Vec2& q) { return FiveBar::G(kin(robot, q)); }, s.q, s.qd);
    w.add(relErr(robot.operational(k, s.qd).Gdot, Gfd), str(s.q));
  }
}

TEST(Operational, MdotXMinusTwoCXIsSkewSymmetric) {
  // eq. (7) "still holds": w^T (Mdot_x - 2 C_x) w = 0, with Mdot_x analytic
  // (Gdot M G^T + G Mdot G^T + G M Gdot^T) and by central differences of M_x along qd.
  const FiveBar robot = verticalRobot();
  const auto states = randomStates(robot, kSamples, 0.15, 10.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  Worst wa("|w^T (Mdot_x - 2C_x) w| / (|Mdot_x| |w|^2), analytic", 1e-12);
  Worst wf("same with Mdot_x by differences of M_x along qd", kFdTol);
  Worst wm("analytic Mdot_x vs differences of M_x (relative)", kFdTol);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const FiveBar::Operational o = robot.operational(k, s.qd);
    const Mat2 G = FiveBar::G(k), M = robot.massMatrix(k);
    const auto dM = robot.massMatrixDerivative(k);
    const Mat2 Mdot = dM[0] * s.qd[0] + dM[1] * s.qd[1];
    const Mat2 Mxdot =
        o.Gdot * M * G.transpose() + G * Mdot * G.transpose() + G * M * o.Gdot.transpose();
    const Mat2 Mxdot_fd = centralDiff(
        [&](const Vec2& q) { return robot.operational(kin(robot, q), s.qd).M_x; }, s.q, s.qd);
    wm.add(relErr(Mxdot, Mxdot_fd), str(s.q));
    for (int t = 0; t < 4; ++t) {
      const Vec2 w(u(rng), u(rng));
      const double n2 = w.squaredNorm() * Mxdot.norm();
      wa.add(std::abs(w.dot((Mxdot - 2 * o.C_x) * w)) / n2, str(s.q));
      wf.add(std::abs(w.dot((Mxdot_fd - 2 * o.C_x) * w)) / n2, str(s.q));
    }
  }
}

}  // namespace
}  // namespace fivebar::test
