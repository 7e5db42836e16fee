// Properties of the Jacobians (eq. 1-2, 5b): J, the passive-joint and point-mass Jacobians and
// their derivatives against central finite differences of the positions, the duality G = J^-T,
// and the velocity-product term Jdot qdot.

#include <gtest/gtest.h>

#include "model_test_support.hpp"

namespace fivebar::test {
namespace {

// Finite differences are taken with h = 1e-6 rad at poses whose every singularity measure is
// >= 0.15; truncation (~h^2) and round-off (~eps/h) stay below 1e-8 relative, so 1e-6 has margin
// and still catches any wrong term (those are O(1) relative).
constexpr double kFdTol = 1e-6;
constexpr int kSamples = 400;

TEST(Jacobian, MatchesFiniteDifferencesOfTheDirectKinematics) {
  const FiveBar robot;
  const auto states = randomStates(robot, kSamples);
  ASSERT_EQ(states.size(), static_cast<size_t>(kSamples));
  Worst w("J vs central differences of forward(q) (relative)", kFdTol);
  for (const State& s : states) {
    const Mat2 Jfd = fdJacobian([&](const Vec2& q) { return robot.forward(q); }, s.q);
    w.add(relErr(kin(robot, s.q).J, Jfd), str(s.q));
  }
}

TEST(Jacobian, PassiveJointJacobiansMatchFiniteDifferences) {
  const FiveBar robot;
  const auto states = randomStates(robot, kSamples);
  Worst w("passiveJacobian vs differences of passiveAngles (relative)", kFdTol);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const Vec2 th = robot.passiveAngles(s.q);
    // Differences of the unwrapped angles.
    const auto theta = [&](const Vec2& q) {
      return Vec2(th + wrapAngles(robot.passiveAngles(q) - th));
    };
    const Mat2 Jfd = fdJacobian(theta, s.q);
    for (int leg = 0; leg < 2; ++leg)
      w.add(relErr(robot.passiveJacobian(k, leg), Jfd.row(leg)), str(s.q));
  }
}

TEST(Jacobian, EveryPointMassJacobianMatchesFiniteDifferences) {
  const FiveBar robot(mixedMassParams());
  const auto states = randomStates(robot, kSamples / 2);
  Worst w("pointJacobian vs differences of pointPosition (relative)", kFdTol);
  Worst pos("pointPosition vs from-scratch position (m)", 1e-14);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    for (const PointMass& pm : robot.params().masses) {
      const auto p = [&](const Vec2& q) { return robot.pointPosition(kin(robot, q), pm); };
      w.add(relErr(robot.pointJacobian(k, pm), fdJacobian(p, s.q)), pm.name + " at " + str(s.q));
      pos.add((robot.pointPosition(k, pm) - pointPositionFromScratch(robot, s.q, pm)).norm(),
              pm.name);
    }
  }
}

TEST(Jacobian, DualityGJtAndInverse) {
  // G = J^-T (eq. 2: G^+ = G^-1 = J^T): G J^T = I, J Jinv = I, Jinv J = I.
  const FiveBar robot;
  const auto states = randomStates(robot, kSamples);
  Worst w("max of |G J^T - I|, |J Jinv - I|, |Jinv J - I|", 1e-12);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const Mat2 G = FiveBar::G(k);
    w.add(std::max({(G * k.J.transpose() - Mat2::Identity()).norm(),
                    (k.J * k.Jinv - Mat2::Identity()).norm(),
                    (k.Jinv * k.J - Mat2::Identity()).norm()}),
          str(s.q));
    // The static duality: a force f at E is balanced by tau = J^T f, and G maps it back.
    const Vec2 f(0.7, -1.3);
    EXPECT_LT((G * (k.J.transpose() * f) - f).norm(), 1e-12 * f.norm());
  }
}

TEST(Jacobian, JacobianDerivativesMatchFiniteDifferences) {
  const FiveBar robot(mixedMassParams());
  const auto states = randomStates(robot, kSamples / 2);
  Worst wJ("jacobianDerivative vs differences of J (relative)", kFdTol);
  Worst wJj("pointJacobianDerivative vs differences of J_j (relative)", kFdTol);
  Worst wM("massMatrixDerivative vs differences of M_q (relative)", kFdTol);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const auto dJ = robot.jacobianDerivative(k);
    const auto dM = robot.massMatrixDerivative(k);
    for (int kk = 0; kk < 2; ++kk) {
      const Vec2 e = kk == 0 ? Vec2::UnitX() : Vec2::UnitY();
      const Mat2 dJfd = centralDiff([&](const Vec2& q) { return kin(robot, q).J; }, s.q, e);
      wJ.add(relErr(dJ[kk], dJfd), str(s.q));
      const Mat2 dMfd =
          centralDiff([&](const Vec2& q) { return robot.massMatrix(kin(robot, q)); }, s.q, e);
      wM.add(relErr(dM[kk], dMfd), str(s.q));
    }
    for (const PointMass& pm : robot.params().masses) {
      const auto dJj = robot.pointJacobianDerivative(k, dJ, pm);
      for (int kk = 0; kk < 2; ++kk) {
        const Vec2 e = kk == 0 ? Vec2::UnitX() : Vec2::UnitY();
        const Mat2 fd = centralDiff(
            [&](const Vec2& q) { return robot.pointJacobian(kin(robot, q), pm); }, s.q, e);
        // Crank masses have dJ_j/dq_k = 0 for the other leg's angle: compare absolutely there.
        wJj.add(relErr(dJj[kk], fd, 1.0), pm.name + " at " + str(s.q));
      }
    }
  }
}

TEST(Jacobian, AccelerationBiasIsJdotTimesQdot) {
  const FiveBar robot;
  const auto states = randomStates(robot, kSamples);
  Worst rate("accelerationBias vs jacobianRate * qd (relative)", 1e-12);
  Worst fdrate("jacobianRate vs differences of J along qd (relative)", kFdTol);
  Worst second("accelerationBias vs 2nd difference of E(q + t qd) (relative)", 1e-5);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const Vec2 a = robot.accelerationBias(k, s.qd);
    const Mat2 Jdot = robot.jacobianRate(k, s.qd);
    rate.add(relErr(a, Vec2(Jdot * s.qd)), str(s.q));
    // d/dt J along q(t) = q + t qd.
    fdrate.add(relErr(Jdot, centralDiff([&](const Vec2& q) { return kin(robot, q).J; }, s.q, s.qd)),
               str(s.q));
    // d^2/dt^2 E(q + t qd) at t = 0 is the end-effector acceleration at qddot = 0. The second
    // difference has truncation ~ (h |qd|)^2 and round-off ~ eps/(h |qd|)^2: a joint step
    // h |qd| = 1e-4 rad balances them near 1e-8.
    const double h = 1e-4 / s.qd.norm();
    const Vec2 E0 = robot.forward(s.q);
    const Vec2 a_fd =
        (robot.forward(s.q + h * s.qd) - 2 * E0 + robot.forward(s.q - h * s.qd)) / (h * h);
    second.add(relErr(a, a_fd), str(s.q));
  }
}

}  // namespace
}  // namespace fivebar::test
