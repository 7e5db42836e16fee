#pragma once
// Shared helpers of the model property tests (tests/model/*.cpp): workspace grids, random
// states clear of singularities, central finite differences, worst-error bookkeeping.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "core/model/fivebar.hpp"

namespace fivebar::test {

/// Step of the central finite differences of first derivatives (rad).
inline constexpr double kFdStep = 1e-6;

/// Angle difference wrapped to (-pi, pi].
inline double wrapAngle(double a) {
  return std::remainder(a, 2 * std::numbers::pi);
}
inline Vec2 wrapAngles(const Vec2& a) {
  return Vec2(wrapAngle(a[0]), wrapAngle(a[1]));
}

inline double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Poses E on a square grid (spacing `step`, |x|, |y| <= half) that the robot accepts.
inline std::vector<Vec2> workspaceGrid(const FiveBar& robot, double step = 0.01,
                                       double half = 0.7) {
  std::vector<Vec2> poses;
  const int n = static_cast<int>(std::lround(half / step));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const Vec2 E(i * step, j * step);
      if (robot.poseOk(E)) poses.push_back(E);
    }
  return poses;
}

/// One random state of the robot: a configuration clear of the singularities, a velocity and a
/// torque.
struct State {
  Vec2 q, qd, tau;
};

/// `n` random states with every singularity measure >= `margin` (far from both kinds, so that
/// finite differences are well conditioned), joint speeds up to `max_qd` rad/s and torques up to
/// 1 N m. Deterministic (fixed seed).
inline std::vector<State> randomStates(const FiveBar& robot, int n, double margin = 0.15,
                                       double max_qd = 8.0, unsigned seed = 20240607u) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-0.5, 0.5), uy(-0.6, 0.6), u(-1.0, 1.0);
  std::vector<State> out;
  int tries = 0;
  while (static_cast<int>(out.size()) < n && ++tries < 1000000) {
    const Vec2 E(ux(rng), uy(rng));
    if (!robot.poseOk(E)) continue;
    const Vec2 q = robot.inverse(E);
    const SingularityMeasure s = robot.singularity(q);
    if (std::min({s.leg_sin[0], s.leg_sin[1], s.rod_sin}) < margin) continue;
    out.push_back({q, max_qd * Vec2(u(rng), u(rng)), Vec2(u(rng), u(rng))});
  }
  return out;
}

inline Kinematics kin(const FiveBar& robot, const Vec2& q) {
  Kinematics k;
  EXPECT_TRUE(robot.kinematics(q, k)) << "q = " << q.transpose();
  return k;
}

/// Central difference of a matrix- or vector-valued f(q) along direction v:
/// (f(q + h v) - f(q - h v)) / 2h.
template <class F>
auto centralDiff(F f, const Vec2& q, const Vec2& v, double h = kFdStep) {
  using R = std::decay_t<decltype(f(q))>;
  const R plus = f(q + h * v), minus = f(q - h * v);
  return R((plus - minus) / (2 * h));
}

/// Finite-difference Jacobian of f: R^2 -> R^2 (columns along e_0, e_1).
template <class F>
Mat2 fdJacobian(F f, const Vec2& q, double h = kFdStep) {
  Mat2 J;
  J.col(0) = centralDiff(f, q, Vec2::UnitX(), h);
  J.col(1) = centralDiff(f, q, Vec2::UnitY(), h);
  return J;
}

/// Finite-difference gradient of a scalar f: R^2 -> R.
template <class F>
Vec2 fdGradient(F f, const Vec2& q, double h = kFdStep) {
  const Vec2 e0 = Vec2::UnitX(), e1 = Vec2::UnitY();
  return Vec2((f(q + h * e0) - f(q - h * e0)) / (2 * h), (f(q + h * e1) - f(q - h * e1)) / (2 * h));
}

/// ||a - b|| / ||b|| (b nonzero), or ||a - b|| when ||b|| is below `floor`.
template <class A, class B>
double relErr(const A& a, const B& b, double floor = 1e-300) {
  return (a - b).norm() / std::max(b.norm(), floor);
}

/// Worst error of a property over the samples, printed at the end of the test so that the run
/// shows the measured margin next to the tolerance.
class Worst {
 public:
  Worst(std::string what, double tol) : what_(std::move(what)), tol_(tol) {}
  Worst(const Worst&) = delete;
  Worst& operator=(const Worst&) = delete;
  ~Worst() {
    std::printf("[ measured ] %-58s worst %.3g  (tolerance %.3g, %d samples)\n", what_.c_str(),
                worst_, tol_, n_);
  }
  /// Records e and checks it against the tolerance. Returns false (after the failure) if above.
  bool add(double e, const std::string& where = {}) {
    ++n_;
    worst_ = std::max(worst_, std::isnan(e) ? std::numeric_limits<double>::infinity() : e);
    if (e <= tol_) return true;
    ADD_FAILURE() << what_ << ": error " << e << " > " << tol_ << (where.empty() ? "" : " at ")
                  << where;
    return false;
  }
  double worst() const { return worst_; }
  int count() const { return n_; }

 private:
  std::string what_;
  double tol_;
  double worst_ = 0;
  int n_ = 0;
};

inline std::string str(const Vec2& v) {
  char b[64];
  std::snprintf(b, sizeof b, "(%.9g, %.9g)", v.x(), v.y());
  return b;
}

/// Point masses at interior fractions too (the defaults sit at s = 0 and s = 1 only), so that
/// every branch of the point-mass Jacobians is exercised.
inline RobotParams mixedMassParams() {
  RobotParams p;
  p.masses = RobotParams::defaultMasses();
  p.masses.push_back({"crank0_mid", Body::Crank, 0, 0.4, 0.05});
  p.masses.push_back({"crank1_mid", Body::Crank, 1, 0.7, 0.03});
  p.masses.push_back({"rod0_mid", Body::Rod, 0, 0.3, 0.04});
  p.masses.push_back({"rod1_mid", Body::Rod, 1, 0.6, 0.02});
  p.masses.push_back({"tool_extra", Body::EndEffector, 0, 1.0, 0.1});
  return p;
}

/// Position of a point mass computed from scratch (elbows() and forward(), not Kinematics):
/// the independent reference of the point-mass tests.
inline Vec2 pointPositionFromScratch(const FiveBar& robot, const Vec2& q, const PointMass& pm) {
  const auto B = robot.elbows(q);
  const Vec2 E = robot.forward(q);
  const RobotParams& p = robot.params();
  switch (pm.body) {
    case Body::Crank:
      return p.A[pm.leg] + pm.s * (B[pm.leg] - p.A[pm.leg]);
    case Body::Rod:
      return B[pm.leg] + pm.s * (E - B[pm.leg]);
    case Body::EndEffector:
      break;
  }
  return E;
}

}  // namespace fivebar::test
