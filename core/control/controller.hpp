#pragma once
// The cascade controller of one FIVEBAR (paper section III, Fig. 3 and 7):
//   position PTD K_pos per Cartesian axis (eq. 11, 12) with velocity feed-forward,
//   velocity PI K_vel with its anti-windup strategy and the saturation (anti_windup.hpp),
//   the saturation bound u_max static or from tau_max by eq. (24),
//   exact linearization by inverse dynamics, eq. (9), with the controller's own model M^.

#include <memory>

#include "core/control/anti_windup.hpp"
#include "core/control/design.hpp"
#include "core/control/trajectory.hpp"
#include "core/model/fivebar.hpp"
#include "core/params/param_set.hpp"

namespace fivebar {

struct ControllerOutput {
  Vec2 x = Vec2::Zero(), xd = Vec2::Zero();  ///< the controller's estimate of E and its velocity
  Vec2 xd_cmd = Vec2::Zero();                ///< velocity command of the position loop
  Vec2 u = Vec2::Zero();                     ///< into the saturation (m/s^2)
  Vec2 v = Vec2::Zero();                     ///< out of the saturation (m/s^2)
  Vec2 u_max = Vec2::Zero();                 ///< bounds in use
  Vec2 tau = Vec2::Zero();                   ///< torque command, eq. (9)
  Vec2 gamma = Vec2::Zero();
  int k = -1;
  Kinematics kin;  ///< the controller's kinematics at the measured q
  bool ok = true;
};

class Controller {
 public:
  explicit Controller(const ParamSet& p);
  Controller(const ParamSet& p, AwMode mode);
  void reset();
  /// One sample from the encoders q, qd (direct kinematics gives x, xd = J qd).
  ControllerOutput step(const Reference& ref, const Vec2& q, const Vec2& qd);
  /// The same with the kinematics at q already computed (by a plant whose robot has this
  /// controller's geometry, FiveBar::sameGeometry): the result is identical, one direct
  /// kinematics cheaper.
  ControllerOutput step(const Reference& ref, const Vec2& q, const Vec2& qd, const Kinematics& atQ);
  /// One sample with the Cartesian state measured directly (the ideal plant); q, qd are still
  /// used for the torque of eq. (9).
  ControllerOutput stepCartesian(const Reference& ref, const Vec2& x, const Vec2& xd, const Vec2& q,
                                 const Vec2& qd);

  const AxisDesign& design() const { return design_; }
  const FiveBar& model() const { return model_; }
  AwMode mode() const { return mode_; }
  double Ts() const { return Ts_; }

  /// eq. (24): the per-axis bound s w (w = the static u_max as shape) that keeps
  /// |tau_j| <= tau_max,j for every u in the box, at the state (k, qd). With
  /// tau = A u + b (A = M_q J^-1, b = the bias of eq. 9):  s = min_j (tau_max,j - |b_j|) /
  /// sum_i |A_ji| w_i, clipped below at 1e-3 (eq. 24 needs u_max > 0).
  Vec2 torqueBound(const Kinematics& k, const Vec2& qd, const Vec2& w) const;
  /// eq. (9) written out: tau = G^-1 (M_x v + C_x xdot + eta_x) = M_q J^-1 (v - Jdot qd) +
  /// C_q qd + eta_q (the fast, equal form).
  Vec2 linearize(const Kinematics& k, const Vec2& qd, const Vec2& v) const;

 private:
  /// The model's terms at one state (k, qd) that eq. (9) and eq. (24) share.
  struct Terms {
    Vec2 aE;   ///< Jdot qd (FiveBar::accelerationBias)
    Mat2 M;    ///< M_q
    Vec2 Cqd;  ///< C_q qd
    Vec2 eta;  ///< eta_q
  };
  Terms terms(const Kinematics& k, const Vec2& qd) const;
  static Vec2 linearize(const Kinematics& k, const Terms& t, const Vec2& v);
  Vec2 torqueBound(const Kinematics& k, const Terms& t, const Vec2& w) const;
  void finish(const Reference& ref, ControllerOutput& o, const Vec2& qd);
  AwMode mode_;
  FiveBar model_;  ///< the controller's model M^ (nominal)
  AxisDesign design_;
  double Ts_;
  bool vff_, aff_, torqueMode_;
  Vec2 umaxStatic_;
  DiscreteFilter kpos_[2];
  std::unique_ptr<VelocityLoop> vloop_;
};

}  // namespace fivebar
