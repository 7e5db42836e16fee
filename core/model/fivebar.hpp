#pragma once
// The FIVEBAR model (paper section II): kinematics, Jacobians (eq. 1-2) and discrete-mass
// dynamics in joint space (eq. 4-7) and operational space (eq. 8).
//
// Fixed model, explicit state (Pinocchio's Model/Data): FiveBar holds the constants;
// every per-configuration quantity is computed into a Kinematics value passed in and out.
//
// Notation: q = (q_0, q_1) motor angles, A_i motor axes, B_i elbows, E end effector,
// r_i = (E - B_i)/l2_i the unit rod direction, t_i = dB_i/dq_i the crank tangent (times l1_i).

#include <array>
#include <optional>
#include <string>

#include "core/common/error.hpp"
#include "core/model/robot_params.hpp"

namespace fivebar {

/// Distances to the two kinds of singularity at one pose (1 = far, 0 = singular).
struct SingularityMeasure {
  std::array<double, 2> leg_sin{};  ///< |sin| of crank-rod angle of each leg (type 1)
  double rod_sin = 0;               ///< |sin| of rod-rod angle (type 2)
};

/// Everything first-order at one configuration q (computed by FiveBar::kinematics).
struct Kinematics {
  Vec2 q = Vec2::Zero();
  std::array<Vec2, 2> B{};   ///< elbows
  Vec2 E = Vec2::Zero();     ///< end effector
  std::array<Vec2, 2> r{};   ///< unit rod directions (E - B_i)/l2_i
  std::array<Vec2, 2> Bq{};  ///< dB_i/dq_i = l1_i (-sin q_i, cos q_i)
  Mat2 A = Mat2::Zero();     ///< rows r_i^T: A xdot = diag(r_i . Bq_i) qdot
  Mat2 J = Mat2::Zero();     ///< xdot = J qdot (2 x 2)
  Mat2 Jinv = Mat2::Zero();  ///< J^-1 = G^T
  SingularityMeasure sing;
};

class FiveBar {
 public:
  explicit FiveBar(RobotParams params = {});
  const RobotParams& params() const { return p_; }
  /// Whether `other` has this robot's geometry (axes, link lengths, working and assembly
  /// modes): then kinematics() gives the same result for both.
  bool sameGeometry(const RobotParams& other) const noexcept {
    return p_.A == other.A && p_.crank == other.crank && p_.rod == other.rod &&
           p_.working_mode == other.working_mode && p_.assembly_mode == other.assembly_mode;
  }

  // ---- kinematics --------------------------------------------------------------------------
  /// Analytic direct kinematics: E from q (intersection of the two rod circles, in the
  /// configured assembly mode). Throws KinematicsError when the circles do not meet.
  Vec2 forward(const Vec2& q) const;
  /// Inverse kinematics: q from E in the configured working mode. Throws KinematicsError
  /// when E is out of reach of a leg.
  Vec2 inverse(const Vec2& E) const;
  /// Non-throwing forms (hot path). Return false when the pose does not exist.
  bool tryForward(const Vec2& q, Vec2& E) const noexcept;
  bool tryInverse(const Vec2& E, Vec2& q) const noexcept;
  /// Elbow positions B_i(q).
  std::array<Vec2, 2> elbows(const Vec2& q) const;
  /// Passive joint angles theta_i of the rods (world frame): E = B_i + l2_i (cos, sin)(theta_i).
  Vec2 passiveAngles(const Vec2& q) const;

  /// Kinematics at q (no singularity check). False when the direct kinematics fails.
  bool kinematics(const Vec2& q, Kinematics& k) const noexcept;
  /// Kinematics at q, throwing KinematicsError (naming the kind) when out of reach or closer
  /// to a singularity than the margins of RobotParams.
  Kinematics checkedKinematics(const Vec2& q) const;
  /// Singularity measures at q (throws when out of reach).
  SingularityMeasure singularity(const Vec2& q) const;
  /// True when the pose E is reachable and clear of both singularity margins; otherwise false,
  /// and *why (if given) says which.
  bool poseOk(const Vec2& E, std::string* why = nullptr) const;
  /// Throws KinematicsError naming the problem if !poseOk(E).
  void checkPose(const Vec2& E, const std::string& context = {}) const;

  // ---- Jacobians (eq. 1-2) ---------------------------------------------------------------
  /// G = J^-T, so that f = G tau (eq. 2: G^+ = G^-1 = J^T).
  static Mat2 G(const Kinematics& k) { return k.Jinv.transpose(); }
  /// Passive joint Jacobian: thetadot_i = Jp_i qdot (1 x 2).
  Eigen::RowVector2d passiveJacobian(const Kinematics& k, int leg) const;
  /// Position of point mass j.
  Vec2 pointPosition(const Kinematics& k, const PointMass& pm) const;
  /// Jacobian of point mass j: pdot = J_j qdot (2 x 2), a linear combination of J and the
  /// crank tangents (eq. 5b).
  Mat2 pointJacobian(const Kinematics& k, const PointMass& pm) const;
  /// Analytic partial derivatives dJ/dq_k (k = 0, 1).
  std::array<Mat2, 2> jacobianDerivative(const Kinematics& k) const;
  /// dJ_j/dq_k of a point mass.
  std::array<Mat2, 2> pointJacobianDerivative(const Kinematics& k, const std::array<Mat2, 2>& dJ,
                                              const PointMass& pm) const;
  /// Jdot qdot: end-effector acceleration at qddot = 0 (velocity-product term).
  Vec2 accelerationBias(const Kinematics& k, const Vec2& qd) const;
  /// Jdot = sum_k dJ/dq_k qdot_k.
  Mat2 jacobianRate(const Kinematics& k, const Vec2& qd) const;

  // ---- dynamics in joint space (eq. 4-7) ---------------------------------------------------
  /// M_q = sum_j m_j J_j^T J_j + diag(I_m, I_m) (eq. 5b), by the aggregated fast form.
  Mat2 massMatrix(const Kinematics& k) const;
  /// M_q summed mass by mass (the literal eq. 5b, for tests and teaching).
  Mat2 massMatrixByPointMasses(const Kinematics& k) const;
  /// dM_q/dq_k (k = 0, 1), analytic.
  std::array<Mat2, 2> massMatrixDerivative(const Kinematics& k) const;
  /// C_q by the Christoffel/Kronecker form of eq. (6), with analytic dM_q/dq.
  Mat2 coriolisMatrix(const Kinematics& k, const Vec2& qd) const;
  /// C_q qdot by the fast point-mass form sum_j m_j J_j^T Jdot_j qdot (equal to eq. 6 times qdot).
  Vec2 coriolisVector(const Kinematics& k, const Vec2& qd) const;
  /// The same with aE = accelerationBias(k, qd) already computed (the controller's eq. 9 needs
  /// it too): bit for bit the two-argument form.
  Vec2 coriolisVector(const Kinematics& k, const Vec2& qd, const Vec2& aE) const;
  /// eta_q = dV/dq for the configured gravity vector (eq. 4, 5b): V = -sum_j m_j g . p_j.
  Vec2 gravityVector(const Kinematics& k) const;
  /// Kinetic energy 1/2 qdot^T M_q qdot (eq. 4) and potential energy V (eq. 4).
  double kineticEnergy(const Kinematics& k, const Vec2& qd) const;
  double potentialEnergy(const Kinematics& k) const;
  /// qddot from eq. (5a) with f_ext = 0: M_q qddot = tau - C_q qdot - eta_q.
  Vec2 forwardDynamics(const Kinematics& k, const Vec2& qd, const Vec2& tau) const;

  // ---- dynamics in operational space (eq. 8) -----------------------------------------------
  struct Operational {
    Mat2 M_x, C_x;  ///< eq. (8b)
    Vec2 eta_x;
    Mat2 Gdot;  ///< time derivative of G = J^-T
  };
  /// M_x = G M_q G^T, C_x = G (C_q G^T + M_q Gdot^T), eta_x = G eta_q (eq. 8b).
  Operational operational(const Kinematics& k, const Vec2& qd) const;

 private:
  RobotParams p_;
  // Aggregated point-mass coefficients (see massMatrix): per leg a_i = sum m s^2 (crank) +
  // sum m (1-s)^2 (rod), b_i = sum m s (1-s) (rod); c = sum m s^2 (rods) + sum m (E).
  std::array<double, 2> a_{}, b_{}, gl_{};
  double c_ = 0, gE_ = 0;
  std::array<double, 2> irod_{};  ///< 1 / l2_i
};

}  // namespace fivebar

#include "core/model/fivebar_inline.hpp"  // IWYU pragma: export
