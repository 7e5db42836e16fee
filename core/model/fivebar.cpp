#include "core/model/fivebar.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/LU>  // Matrix::determinant, Matrix::inverse

namespace fivebar {
namespace {

inline Vec2 perp(const Vec2& a) {
  return Vec2(-a.y(), a.x());
}

std::string fmtPose(const Vec2& v) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << v.x() << ", " << v.y() << ")";
  return s.str();
}

}  // namespace

FiveBar::FiveBar(RobotParams params) : p_(std::move(params)) {
  irod_ = {1 / p_.rod[0], 1 / p_.rod[1]};
  for (const PointMass& pm : p_.masses) {
    switch (pm.body) {
      case Body::Crank:
        a_[pm.leg] += pm.m * pm.s * pm.s;
        gl_[pm.leg] += pm.m * pm.s;
        break;
      case Body::Rod:
        a_[pm.leg] += pm.m * (1 - pm.s) * (1 - pm.s);
        b_[pm.leg] += pm.m * pm.s * (1 - pm.s);
        c_ += pm.m * pm.s * pm.s;
        gl_[pm.leg] += pm.m * (1 - pm.s);
        gE_ += pm.m * pm.s;
        break;
      case Body::EndEffector:
        c_ += pm.m;
        gE_ += pm.m;
        break;
    }
  }
}

// ---- kinematics ------------------------------------------------------------------------------

std::array<Vec2, 2> FiveBar::elbows(const Vec2& q) const {
  return {p_.A[0] + p_.crank[0] * Vec2(std::cos(q[0]), std::sin(q[0])),
          p_.A[1] + p_.crank[1] * Vec2(std::cos(q[1]), std::sin(q[1]))};
}

bool FiveBar::tryForward(const Vec2& q, Vec2& E) const noexcept {
  const auto B = elbows(q);
  const Vec2 d = B[1] - B[0];
  const double D2 = d.squaredNorm();
  if (!(D2 > 1e-24)) return false;
  const double D = std::sqrt(D2);
  const double r0 = p_.rod[0], r1 = p_.rod[1];
  const double a = (r0 * r0 - r1 * r1 + D2) / (2 * D);  // distance from B_0 along d
  const double h2 = r0 * r0 - a * a;
  if (!(h2 >= 0)) return false;
  E = B[0] + (a / D) * d + (p_.assembly_mode * std::sqrt(h2) / D) * perp(d);
  return true;
}

Vec2 FiveBar::forward(const Vec2& q) const {
  Vec2 E;
  if (!tryForward(q, E))
    throw KinematicsError(KinematicsError::Kind::OutOfReach,
                          "direct kinematics: the rods cannot meet at q = " + fmtPose(q) + " rad");
  return E;
}

bool FiveBar::tryInverse(const Vec2& E, Vec2& q) const noexcept {
  for (int i = 0; i < 2; ++i) {
    const Vec2 d = E - p_.A[i];
    const double rho = d.norm();
    const double l1 = p_.crank[i], l2 = p_.rod[i];
    if (!(rho > 1e-12)) return false;
    const double c = (rho * rho + l1 * l1 - l2 * l2) / (2 * l1 * rho);
    if (!(c >= -1.0 && c <= 1.0)) return false;
    q[i] = std::atan2(d.y(), d.x()) + p_.working_mode[i] * std::acos(c);
  }
  return true;
}

Vec2 FiveBar::inverse(const Vec2& E) const {
  Vec2 q;
  if (!tryInverse(E, q))
    throw KinematicsError(KinematicsError::Kind::OutOfReach,
                          "inverse kinematics: E = " + fmtPose(E) + " m is out of reach of a leg");
  return q;
}

Vec2 FiveBar::passiveAngles(const Vec2& q) const {
  const Vec2 E = forward(q);
  const auto B = elbows(q);
  return Vec2(std::atan2(E.y() - B[0].y(), E.x() - B[0].x()),
              std::atan2(E.y() - B[1].y(), E.x() - B[1].x()));
}

Kinematics FiveBar::checkedKinematics(const Vec2& q) const {
  Kinematics k;
  if (!kinematics(q, k) && !std::isfinite(k.E.sum()))
    throw KinematicsError(KinematicsError::Kind::OutOfReach,
                          "direct kinematics: the rods cannot meet at q = " + fmtPose(q) + " rad");
  for (int i = 0; i < 2; ++i)
    if (!(k.sing.leg_sin[i] >= p_.min_leg_sin)) {
      std::ostringstream s;
      s << "pose E = " << fmtPose(k.E) << " m is too close to a leg singularity (leg " << i
        << " stretched or folded): |sin(crank, rod)| = " << k.sing.leg_sin[i]
        << ", expected >= " << p_.min_leg_sin;
      throw KinematicsError(KinematicsError::Kind::LegSingular, s.str());
    }
  if (!(k.sing.rod_sin >= p_.min_rod_sin)) {
    std::ostringstream s;
    s << "pose E = " << fmtPose(k.E) << " m is too close to a rod singularity (the two rods "
      << "aligned): |sin(rod0, rod1)| = " << k.sing.rod_sin << ", expected >= " << p_.min_rod_sin;
    throw KinematicsError(KinematicsError::Kind::RodsAligned, s.str());
  }
  return k;
}

SingularityMeasure FiveBar::singularity(const Vec2& q) const {
  Kinematics k;
  if (!kinematics(q, k) && !std::isfinite(k.E.sum()))
    throw KinematicsError(KinematicsError::Kind::OutOfReach,
                          "direct kinematics: the rods cannot meet at q = " + fmtPose(q) + " rad");
  return k.sing;
}

bool FiveBar::poseOk(const Vec2& E, std::string* why) const {
  try {
    checkPose(E);
    return true;
  } catch (const KinematicsError& e) {
    if (why) *why = e.what();
    return false;
  }
}

void FiveBar::checkPose(const Vec2& E, const std::string& context) const {
  try {
    const Vec2 q = inverse(E);
    const Kinematics k = checkedKinematics(q);
    // The direct kinematics must return the same pose (same assembly mode).
    if ((k.E - E).norm() > 1e-9)
      throw KinematicsError(
          KinematicsError::Kind::RodsAligned,
          "pose E = " + fmtPose(E) + " m is not reachable in the configured assembly mode");
  } catch (const KinematicsError& e) {
    if (context.empty()) throw;
    throw KinematicsError(e.kind(), context + ": " + e.what());
  }
}

// ---- Jacobians -----------------------------------------------------------------------------

Eigen::RowVector2d FiveBar::passiveJacobian(const Kinematics& k, int leg) const {
  // E = B_i + l2_i (cos, sin)(theta_i)  =>  thetadot_i = n_i . (Edot - Bq_i qdot_i) / l2_i.
  const Vec2 n = perp(k.r[leg]);
  Mat2 JB = Mat2::Zero();
  JB.col(leg) = k.Bq[leg];
  return n.transpose() * (k.J - JB) / p_.rod[leg];
}

Vec2 FiveBar::pointPosition(const Kinematics& k, const PointMass& pm) const {
  switch (pm.body) {
    case Body::Crank:
      return p_.A[pm.leg] + pm.s * (k.B[pm.leg] - p_.A[pm.leg]);
    case Body::Rod:
      return k.B[pm.leg] + pm.s * (k.E - k.B[pm.leg]);
    case Body::EndEffector:
      break;
  }
  return k.E;
}

Mat2 FiveBar::pointJacobian(const Kinematics& k, const PointMass& pm) const {
  Mat2 JB = Mat2::Zero();
  if (pm.body != Body::EndEffector) JB.col(pm.leg) = k.Bq[pm.leg];
  switch (pm.body) {
    case Body::Crank:
      return pm.s * JB;
    case Body::Rod:
      return (1 - pm.s) * JB + pm.s * k.J;
    case Body::EndEffector:
      break;
  }
  return k.J;
}

std::array<Mat2, 2> FiveBar::jacobianDerivative(const Kinematics& k) const {
  // J = A^-1 Bd  =>  dJ/dq_k = A^-1 (dBd/dq_k - dA/dq_k J), with
  // dr_i/dq_k = (J e_k - Bq_i delta_ik)/l2_i and d(r_i . Bq_i)/dq_k = dr_i/dq_k . Bq_i +
  // r_i . Bqq_i delta_ik, Bqq_i = d^2 B_i/dq_i^2 = -(B_i - A_i).
  const Mat2 Ainv = k.A.inverse();
  std::array<Mat2, 2> dJ;
  for (int kk = 0; kk < 2; ++kk) {
    Mat2 dA, dBd = Mat2::Zero();
    for (int i = 0; i < 2; ++i) {
      Vec2 dr = k.J.col(kk);
      if (i == kk) dr -= k.Bq[i];
      dr /= p_.rod[i];
      dA.row(i) = dr.transpose();
      dBd(i, i) = dr.dot(k.Bq[i]);
      if (i == kk) dBd(i, i) += k.r[i].dot(-(k.B[i] - p_.A[i]));
    }
    dJ[kk] = Ainv * (dBd - dA * k.J);
  }
  return dJ;
}

std::array<Mat2, 2> FiveBar::pointJacobianDerivative(const Kinematics& k,
                                                     const std::array<Mat2, 2>& dJ,
                                                     const PointMass& pm) const {
  std::array<Mat2, 2> d;
  for (int kk = 0; kk < 2; ++kk) {
    Mat2 dJB = Mat2::Zero();
    if (pm.body != Body::EndEffector && pm.leg == kk)
      dJB.col(kk) = -(k.B[kk] - p_.A[kk]);  // d(Bq_i)/dq_i = Bqq_i
    switch (pm.body) {
      case Body::Crank:
        d[kk] = pm.s * dJB;
        break;
      case Body::Rod:
        d[kk] = (1 - pm.s) * dJB + pm.s * dJ[kk];
        break;
      case Body::EndEffector:
        d[kk] = dJ[kk];
        break;
    }
  }
  return d;
}

Mat2 FiveBar::jacobianRate(const Kinematics& k, const Vec2& qd) const {
  const auto dJ = jacobianDerivative(k);
  return dJ[0] * qd[0] + dJ[1] * qd[1];
}

// ---- dynamics --------------------------------------------------------------------------------

Mat2 FiveBar::massMatrixByPointMasses(const Kinematics& k) const {
  Mat2 M = p_.I_m * Mat2::Identity();
  for (const PointMass& pm : p_.masses) {
    const Mat2 Jj = pointJacobian(k, pm);
    M += pm.m * Jj.transpose() * Jj;
  }
  return M;
}

std::array<Mat2, 2> FiveBar::massMatrixDerivative(const Kinematics& k) const {
  const auto dJ = jacobianDerivative(k);
  std::array<Mat2, 2> dM{Mat2::Zero(), Mat2::Zero()};
  for (const PointMass& pm : p_.masses) {
    const Mat2 Jj = pointJacobian(k, pm);
    const auto dJj = pointJacobianDerivative(k, dJ, pm);
    for (int kk = 0; kk < 2; ++kk) {
      const Mat2 t = Jj.transpose() * dJj[kk];
      dM[kk] += pm.m * (t + t.transpose());
    }
  }
  return dM;
}

Mat2 FiveBar::coriolisMatrix(const Kinematics& k, const Vec2& qd) const {
  // eq. (6): C = 1/2 {(qd^T (x) I) - (I (x) qd^T)} dM/dq + 1/2 {(I (x) qd^T) dM/dq}^T, with
  // dM/dq the (n^2 x n) stack [dM/dq_0; dM/dq_1]. Then (qd^T (x) I) dM/dq = Mdot and
  // Y := (I (x) qd^T) dM/dq has rows Y_i = qd^T dM/dq_i.
  const auto dM = massMatrixDerivative(k);
  const Mat2 Mdot = dM[0] * qd[0] + dM[1] * qd[1];
  Mat2 Y;
  for (int i = 0; i < 2; ++i) Y.row(i) = qd.transpose() * dM[i];
  return 0.5 * (Mdot - Y) + 0.5 * Y.transpose();
}

double FiveBar::kineticEnergy(const Kinematics& k, const Vec2& qd) const {
  return 0.5 * qd.dot(massMatrix(k) * qd);
}

double FiveBar::potentialEnergy(const Kinematics& k) const {
  double V = 0;
  for (const PointMass& pm : p_.masses) V -= pm.m * p_.gravity.dot(pointPosition(k, pm));
  return V;
}

FiveBar::Operational FiveBar::operational(const Kinematics& k, const Vec2& qd) const {
  Operational o;
  const Mat2 G = k.Jinv.transpose();
  const Mat2 M = massMatrix(k);
  const Mat2 C = coriolisMatrix(k, qd);
  const Mat2 Jdot = jacobianRate(k, qd);
  o.Gdot = -G * Jdot.transpose() * G;  // d(J^-T)/dt = -J^-T Jdot^T J^-T
  o.M_x = G * M * G.transpose();
  o.C_x = G * (C * G.transpose() + M * o.Gdot.transpose());
  o.eta_x = G * gravityVector(k);
  return o;
}

}  // namespace fivebar
