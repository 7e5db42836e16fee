#pragma once
// The hot path of the model, defined inline (included by fivebar.hpp; do not include it
// directly): the kinematics and the forward dynamics that the model plant evaluates four times
// per sub-step and the controller once per sample. Inline, so that a caller's locals stay in
// registers across them; the arithmetic is written out in scalars, in a fixed order (results
// are bit-identical wherever they are evaluated: no FMA contraction on the x86-64 baseline).

#include <cmath>
#include <limits>

#include "core/model/fivebar.hpp"

// Forced inline: the plant's RK4 stages then interleave (the kinematics of one stage beside the
// dynamics of another), which out-of-order execution turns into overlap.
#if defined(__GNUC__) || defined(__clang__)
#define FIVEBAR_HOT inline __attribute__((always_inline))
#else
#define FIVEBAR_HOT inline
#endif

namespace fivebar {

FIVEBAR_HOT bool FiveBar::kinematics(const Vec2& q, Kinematics& k) const noexcept {
  // Hot path (four calls per plant sub-step): written out in scalars held in locals (k is only
  // written, so the compiler need not reload through a possible alias), the vector form in the
  // comments.
  const double A0x = p_.A[0].x(), A0y = p_.A[0].y(), A1x = p_.A[1].x(), A1y = p_.A[1].y();
  const double l10 = p_.crank[0], l11 = p_.crank[1], r0 = p_.rod[0], r1 = p_.rod[1];
  const double c0 = std::cos(q[0]), s0 = std::sin(q[0]), c1 = std::cos(q[1]), s1 = std::sin(q[1]);
  // B_i = A_i + l1_i (cos, sin)(q_i),  Bq_i = dB_i/dq_i = l1_i (-sin, cos)(q_i).
  const double B0x = A0x + l10 * c0, B0y = A0y + l10 * s0, B1x = A1x + l11 * c1,
               B1y = A1y + l11 * s1;
  const double t0x = -(l10 * s0), t0y = l10 * c0, t1x = -(l11 * s1), t1y = l11 * c1;
  k.q = q;
  k.B[0] = Vec2(B0x, B0y);
  k.B[1] = Vec2(B1x, B1y);
  k.Bq[0] = Vec2(t0x, t0y);
  k.Bq[1] = Vec2(t1x, t1y);
  // Direct kinematics, as in tryForward but reusing the elbows:
  // E = B_0 + (a/D) d + (sigma sqrt(h2)/D) perp(d), d = B_1 - B_0.
  const double dx = B1x - B0x, dy = B1y - B0y;
  const double D2 = dx * dx + dy * dy;
  // On failure E is NaN: checkedKinematics and singularity tell "out of reach" (no E) from
  // "singular Jacobian" (E exists) by it, and a reused k must not keep the previous E.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(D2 > 1e-24)) {
    k.E = Vec2(nan, nan);
    return false;
  }
  // Divisions are the slow operations here: each divisor is inverted once.
  const double invD = 1 / std::sqrt(D2);
  const double a = (r0 * r0 - r1 * r1 + D2) * (0.5 * invD);
  const double h2 = r0 * r0 - a * a;
  if (!(h2 >= 0)) {
    k.E = Vec2(nan, nan);
    return false;
  }
  const double fa = a * invD, fh = p_.assembly_mode * std::sqrt(h2) * invD;
  const double Ex = B0x + fa * dx + fh * (-dy), Ey = B0y + fa * dy + fh * dx;
  k.E = Vec2(Ex, Ey);
  // Jacobian (eq. 1-2): the constraints |E - B_i| = l2_i give r_i . (Edot - Bq_i qdot_i) = 0,
  // i.e. A Edot = diag(r_i . Bq_i) qdot with A = [r_0^T; r_1^T]; J = A^-1 diag(...).
  // The rows of A are the link-force directions S_i of eq. (1); J^T = G^+ of eq. (2).
  const double ir0 = irod_[0], ir1 = irod_[1];  // 1 / l2_i, computed once
  const double r0x = (Ex - B0x) * ir0, r0y = (Ey - B0y) * ir0;
  const double r1x = (Ex - B1x) * ir1, r1y = (Ey - B1y) * ir1;
  k.r[0] = Vec2(r0x, r0y);
  k.r[1] = Vec2(r1x, r1y);
  k.A << r0x, r0y, r1x, r1y;
  const double detA = r0x * r1y - r1x * r0y;
  const double b0 = r0x * t0x + r0y * t0y, b1 = r1x * t1x + r1y * t1y;  // r_i . Bq_i
  k.sing.rod_sin = std::abs(detA);
  k.sing.leg_sin = {std::abs(b0) / l10, std::abs(b1) / l11};
  // J^-1 = diag(1/b) A  (finite away from leg singularities); J = A^-1 diag(b) with
  // A^-1 = [r1y, -r0y; -r1x, r0x] / det A.
  const double ib0 = 1 / b0, ib1 = 1 / b1, idet = 1 / detA;
  const double Ji00 = r0x * ib0, Ji01 = r0y * ib0, Ji10 = r1x * ib1, Ji11 = r1y * ib1;
  const double J00 = (r1y * idet) * b0, J01 = -(r0y * idet) * b1;
  const double J10 = -(r1x * idet) * b0, J11 = (r0x * idet) * b1;
  k.Jinv << Ji00, Ji01, Ji10, Ji11;
  k.J << J00, J01, J10, J11;
  return std::isfinite(J00 + J01 + J10 + J11) && std::isfinite(Ji00 + Ji01 + Ji10 + Ji11);
}

FIVEBAR_HOT Vec2 FiveBar::accelerationBias(const Kinematics& k, const Vec2& qd) const {
  // Twice differentiated constraint at qddot = 0:
  //   r_i . Eddot = r_i . Bqq_i qdot_i^2 - |Edot - Bq_i qdot_i|^2 / l2_i,  Bqq_i = -(B_i - A_i).
  const Mat2& J = k.J;
  const double Edx = J(0, 0) * qd[0] + J(0, 1) * qd[1], Edy = J(1, 0) * qd[0] + J(1, 1) * qd[1];
  double rhs[2];
  for (int i = 0; i < 2; ++i) {
    const double w = qd[i] * qd[i];
    const double betax = -(k.B[i].x() - p_.A[i].x()) * w, betay = -(k.B[i].y() - p_.A[i].y()) * w;
    const double ux = Edx - k.Bq[i].x() * qd[i], uy = Edy - k.Bq[i].y() * qd[i];
    rhs[i] = (k.r[i].x() * betax + k.r[i].y() * betay) - (ux * ux + uy * uy) / p_.rod[i];
  }
  const Mat2& A = k.A;
  const double idet = 1 / (A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0));
  return Vec2((A(1, 1) * rhs[0] - A(0, 1) * rhs[1]) * idet,
              (-A(1, 0) * rhs[0] + A(0, 0) * rhs[1]) * idet);
}

FIVEBAR_HOT Mat2 FiveBar::massMatrix(const Kinematics& k) const {
  // eq. (5b) with the point-mass Jacobians expanded:
  //   M_q = diag(I_m + a_i l1_i^2) + c J^T J + sum_i b_i (e_i Bq_i^T J + J^T Bq_i e_i^T).
  // Hot path: written out in scalars (M is symmetric; m01 is both off-diagonal entries).
  const Mat2& J = k.J;
  double m00 = c_ * (J(0, 0) * J(0, 0) + J(1, 0) * J(1, 0));
  double m01 = c_ * (J(0, 0) * J(0, 1) + J(1, 0) * J(1, 1));
  double m11 = c_ * (J(0, 1) * J(0, 1) + J(1, 1) * J(1, 1));
  m00 += p_.I_m + a_[0] * p_.crank[0] * p_.crank[0];
  m11 += p_.I_m + a_[1] * p_.crank[1] * p_.crank[1];
  // b_i Bq_i^T J added to row i and column i.
  const Vec2& t0 = k.Bq[0];
  const Vec2& t1 = k.Bq[1];
  const double w00 = b_[0] * (t0.x() * J(0, 0) + t0.y() * J(1, 0));
  const double w01 = b_[0] * (t0.x() * J(0, 1) + t0.y() * J(1, 1));
  const double w10 = b_[1] * (t1.x() * J(0, 0) + t1.y() * J(1, 0));
  const double w11 = b_[1] * (t1.x() * J(0, 1) + t1.y() * J(1, 1));
  m00 += w00;
  m00 += w00;
  m01 += w01;
  m01 += w10;
  m11 += w11;
  m11 += w11;
  Mat2 M;
  M << m00, m01, m01, m11;
  return M;
}

FIVEBAR_HOT Vec2 FiveBar::coriolisVector(const Kinematics& k, const Vec2& qd) const {
  return coriolisVector(k, qd, accelerationBias(k, qd));
}

FIVEBAR_HOT Vec2 FiveBar::coriolisVector(const Kinematics& k, const Vec2& qd,
                                         const Vec2& aE) const {
  // C_q qdot = sum_j m_j J_j^T Jdot_j qdot. With the aggregated coefficients (the crank terms
  // vanish since Bq_i is orthogonal to the centripetal acceleration beta_i = Bqq_i qdot_i^2):
  //   sum_i b_i [e_i (Bq_i . a_E) + J^T beta_i] + c J^T a_E,  a_E = Jdot qdot.
  double sx = c_ * aE.x(), sy = c_ * aE.y();  // the vector J^T multiplies
  double out[2];
  for (int i = 0; i < 2; ++i) {
    const double w = qd[i] * qd[i];
    const double betax = -(k.B[i].x() - p_.A[i].x()) * w, betay = -(k.B[i].y() - p_.A[i].y()) * w;
    out[i] = b_[i] * (k.Bq[i].x() * aE.x() + k.Bq[i].y() * aE.y());
    sx += b_[i] * betax;
    sy += b_[i] * betay;
  }
  const Mat2& J = k.J;
  return Vec2(out[0] + (J(0, 0) * sx + J(1, 0) * sy), out[1] + (J(0, 1) * sx + J(1, 1) * sy));
}

FIVEBAR_HOT Vec2 FiveBar::gravityVector(const Kinematics& k) const {
  // V = -sum_j m_j g . p_j, so eta_q = dV/dq = -sum_j m_j J_j^T g (eq. 4, 5b).
  const Vec2& g = p_.gravity;
  if (g.x() == 0 && g.y() == 0) return Vec2::Zero();  // the default horizontal plane
  const Mat2& J = k.J;
  return Vec2(-gE_ * (J(0, 0) * g.x() + J(1, 0) * g.y()) - gl_[0] * k.Bq[0].dot(g),
              -gE_ * (J(0, 1) * g.x() + J(1, 1) * g.y()) - gl_[1] * k.Bq[1].dot(g));
}

FIVEBAR_HOT Vec2 FiveBar::forwardDynamics(const Kinematics& k, const Vec2& qd,
                                          const Vec2& tau) const {
  const Mat2 M = massMatrix(k);
  const Vec2 rhs = tau - coriolisVector(k, qd) - gravityVector(k);
  const double idet = 1 / (M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0));
  return Vec2(M(1, 1) * rhs[0] - M(0, 1) * rhs[1], -M(1, 0) * rhs[0] + M(0, 0) * rhs[1]) * idet;
}

}  // namespace fivebar
