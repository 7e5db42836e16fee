// Properties of the joint-space dynamics (eq. 4-7): M_q symmetric positive definite and equal
// to the point-mass sum and to the kinetic energy of the point masses, the skew symmetry of
// Mdot - 2C (eq. 7), the Christoffel form of C (eq. 6) against the fast form and against the
// Lagrangian, eta_q = dV/dq, and forwardDynamics solving eq. (5a).

#include <gtest/gtest.h>

#include <limits>

#include <Eigen/LU>

#include "model_test_support.hpp"

namespace fivebar::test {
namespace {

constexpr double kFdTol = 1e-6;  // see jacobian_test.cpp: FD error measured below 1e-8
constexpr int kSamples = 400;

RobotParams vertical(RobotParams p = {}) {
  p.gravity = Vec2(0.0, -9.81);
  return p;
}

/// M_q from mass-matrix derivatives along qd: Mdot = sum_k dM/dq_k qd_k.
Mat2 mdot(const std::array<Mat2, 2>& dM, const Vec2& qd) {
  return dM[0] * qd[0] + dM[1] * qd[1];
}

TEST(MassMatrix, SymmetricPositiveDefiniteOverTheWorkspace) {
  for (const RobotParams& p : {RobotParams{}, mixedMassParams()}) {
    const FiveBar robot(p);
    const auto grid = workspaceGrid(robot);
    ASSERT_GT(grid.size(), 200u);
    Worst sym("|M - M^T| / |M| over the 1 cm workspace grid", 1e-15);
    Worst agg("massMatrix vs massMatrixByPointMasses (relative)", 1e-13);
    double min_ratio = std::numeric_limits<double>::infinity();  // min lambda_min(M) / I_m
    for (const Vec2& E : grid) {
      const Kinematics k = kin(robot, robot.inverse(E));
      const Mat2 M = robot.massMatrix(k);
      sym.add((M - M.transpose()).norm() / M.norm(), str(E));
      agg.add(relErr(M, robot.massMatrixByPointMasses(k)), str(E));
      // M = sum m J_j^T J_j + I_m I >= I_m I. Eigenvalues of the symmetric 2x2, the small one
      // as det / lambda_max (no cancellation).
      const double tr = M.trace(), det = M.determinant();
      const double lmax = tr / 2 + std::sqrt(tr * tr / 4 - det);
      const double lmin = det / lmax;
      EXPECT_GE(lmin, p.I_m * (1 - 1e-12)) << str(E);
      min_ratio = std::min(min_ratio, lmin / p.I_m);
    }
    std::printf("[ measured ] smallest lambda_min(M_q) / I_m over the grid: %.6g (must be >= 1)\n",
                min_ratio);
  }
}

TEST(MassMatrix, MatchesTheKineticEnergyOfThePointMasses) {
  // T = 1/2 sum m_j |v_j|^2 + 1/2 I_m |qd|^2 with v_j from central differences of the positions
  // (computed from scratch by elbows() and forward()) along qd: v_j = d/dt p_j(q + t qd).
  const FiveBar robot(mixedMassParams());
  const RobotParams& p = robot.params();
  const auto states = randomStates(robot, kSamples / 2);
  const auto T_points = [&](const Vec2& q, const Vec2& qd) {
    double T = 0.5 * p.I_m * qd.squaredNorm();
    for (const PointMass& pm : p.masses) {
      const Vec2 v =
          centralDiff([&](const Vec2& x) { return pointPositionFromScratch(robot, x, pm); }, q, qd);
      T += 0.5 * pm.m * v.squaredNorm();
    }
    return T;
  };
  Worst wT("kineticEnergy vs point-mass energy by differences (relative)", kFdTol);
  Worst wM("M_q vs polarization of the point-mass energy (relative)", kFdTol);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const Mat2 M = robot.massMatrix(k);
    const double T = T_points(s.q, s.qd);
    wT.add(std::abs(robot.kineticEnergy(k, s.qd) - T) / T, str(s.q));
    EXPECT_NEAR(robot.kineticEnergy(k, s.qd), 0.5 * s.qd.dot(M * s.qd), 1e-14 * T);
    // Polarization: M_ii = 2 T(e_i), M_01 = T(e_0 + e_1) - T(e_0) - T(e_1).
    const double T0 = T_points(s.q, Vec2::UnitX()), T1 = T_points(s.q, Vec2::UnitY());
    const double T01 = T_points(s.q, Vec2(1, 1));
    Mat2 Mref;
    Mref << 2 * T0, T01 - T0 - T1, T01 - T0 - T1, 2 * T1;
    wM.add(relErr(M, Mref), str(s.q));
  }
}

TEST(Coriolis, MdotMinusTwoCIsSkewSymmetric) {
  // eq. (7): w^T (Mdot - 2 C) w = 0, Mdot = sum_k dM/dq_k qd_k (analytic, checked against
  // differences in jacobian_test.cpp), and once more with Mdot from differences of M_q along qd.
  const FiveBar robot(vertical(mixedMassParams()));
  const auto states = randomStates(robot, kSamples, 0.1, 10.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Worst wa("|w^T (Mdot - 2C) w| / |w|^2, analytic Mdot", 1e-9);
  Worst wr("same, relative to |Mdot|", 1e-13);
  Worst wf("|w^T (Mdot_fd - 2C) w| / (|Mdot| |w|^2), Mdot by differences", kFdTol);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const Mat2 Md = mdot(robot.massMatrixDerivative(k), s.qd);
    const Mat2 C = robot.coriolisMatrix(k, s.qd);
    const Mat2 Mdfd =
        centralDiff([&](const Vec2& q) { return robot.massMatrix(kin(robot, q)); }, s.q, s.qd);
    for (int t = 0; t < 4; ++t) {
      const Vec2 w(u(rng), u(rng));
      const double n2 = w.squaredNorm();
      const double e = std::abs(w.dot((Md - 2 * C) * w));
      wa.add(e / n2, str(s.q));
      wr.add(e / (n2 * Md.norm()), str(s.q));
      wf.add(std::abs(w.dot((Mdfd - 2 * C) * w)) / (n2 * Md.norm()), str(s.q));
    }
  }
}

TEST(Coriolis, MatrixTimesVelocityEqualsTheFastForm) {
  const FiveBar robot(mixedMassParams());
  const auto states = randomStates(robot, kSamples, 0.1, 10.0);
  Worst w("coriolisMatrix * qd vs coriolisVector (relative)", 1e-12);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    w.add(relErr(Vec2(robot.coriolisMatrix(k, s.qd) * s.qd), robot.coriolisVector(k, s.qd)),
          str(s.q));
  }
}

TEST(Coriolis, ChristoffelFormEqualsTheLagrangian) {
  // Lagrange II (eq. 3) with V = 0: d/dt(M qd) - dT/dq = M qdd + C qd for any qdd. Both terms on
  // the left by central differences: along (q + t qd, qd + t qdd) and along each e_k.
  const FiveBar robot(mixedMassParams());
  const auto states = randomStates(robot, kSamples / 2, 0.1, 10.0);
  Worst w("M qdd + C qd vs d/dt(M qd) - dT/dq by differences (rel.)", kFdTol);
  const double h = kFdStep;
  for (const State& s : states) {
    const Vec2 qdd = 100.0 * s.tau;  // arbitrary joint acceleration (rad/s^2)
    const Kinematics k = kin(robot, s.q);
    const auto Mqd = [&](double t) {
      return Vec2(robot.massMatrix(kin(robot, s.q + t * s.qd)) * (s.qd + t * qdd));
    };
    const Vec2 ddt = (Mqd(h) - Mqd(-h)) / (2 * h);
    const Vec2 dTdq =
        fdGradient([&](const Vec2& q) { return robot.kineticEnergy(kin(robot, q), s.qd); }, s.q);
    const Vec2 lhs = ddt - dTdq;
    const Vec2 rhs = robot.massMatrix(k) * qdd + robot.coriolisMatrix(k, s.qd) * s.qd;
    w.add(relErr(rhs, lhs), str(s.q));
    // The velocity terms alone (qdd = 0) are C qd, the fast form included.
    const Vec2 Cqd_fd =
        centralDiff([&](const Vec2& q) { return Vec2(robot.massMatrix(kin(robot, q)) * s.qd); },
                    s.q, s.qd) -
        dTdq;
    w.add(relErr(robot.coriolisVector(k, s.qd), Cqd_fd), str(s.q));
  }
}

TEST(Gravity, GravityVectorIsTheGradientOfThePotential) {
  // Vertical setup (0, -9.81) and a tilted one (the x component too).
  for (const Vec2& g : {Vec2(0.0, -9.81), Vec2(3.0, -9.3)}) {
    RobotParams p = mixedMassParams();
    p.gravity = g;
    const FiveBar robot(p);
    const auto states = randomStates(robot, kSamples / 2);
    Worst w("gravityVector vs differences of potentialEnergy (relative)", kFdTol);
    Worst v("potentialEnergy vs -sum m g . p_j from scratch (J)", 1e-14);
    for (const State& s : states) {
      const Kinematics k = kin(robot, s.q);
      const Vec2 dV =
          fdGradient([&](const Vec2& q) { return robot.potentialEnergy(kin(robot, q)); }, s.q);
      w.add(relErr(robot.gravityVector(k), dV), str(s.q));
      double Vref = 0;
      for (const PointMass& pm : p.masses)
        Vref -= pm.m * g.dot(pointPositionFromScratch(robot, s.q, pm));
      v.add(std::abs(robot.potentialEnergy(k) - Vref), str(s.q));
    }
  }
  // Horizontal plane (the default): no gravity terms at all.
  const FiveBar flat;
  const Kinematics k = kin(flat, flat.inverse(Vec2(0.05, 0.3)));
  EXPECT_EQ(flat.gravityVector(k), Vec2::Zero());
  EXPECT_EQ(flat.potentialEnergy(k), 0.0);
}

TEST(ForwardDynamics, SolvesEquation5a) {
  // M_q qdd + C_q qd + eta_q = tau (eq. 5a, f_ext = 0), with C_q by the Christoffel form.
  const FiveBar robot(vertical(mixedMassParams()));
  const auto states = randomStates(robot, kSamples, 0.1, 10.0);
  Worst w("|M qdd + C qd + eta - tau| / (|M qdd| + |tau|)", 1e-13);
  for (const State& s : states) {
    const Kinematics k = kin(robot, s.q);
    const Vec2 qdd = robot.forwardDynamics(k, s.qd, s.tau);
    const Mat2 M = robot.massMatrix(k);
    const Vec2 res =
        M * qdd + robot.coriolisMatrix(k, s.qd) * s.qd + robot.gravityVector(k) - s.tau;
    w.add(res.norm() / ((M * qdd).norm() + s.tau.norm()), str(s.q));
    // Linear in tau: M (qdd(tau) - qdd(0)) = tau.
    const Vec2 qdd0 = robot.forwardDynamics(k, s.qd, Vec2::Zero());
    EXPECT_LT((M * (qdd - qdd0) - s.tau).norm(),
              1e-12 * s.tau.norm() * M.norm() * M.inverse().norm());
  }
}

}  // namespace
}  // namespace fivebar::test
