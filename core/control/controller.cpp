#include "core/control/controller.hpp"

#include <algorithm>
#include <cmath>

namespace fivebar {

Controller::Controller(const ParamSet& p) : Controller(p, p.anti_windup.mode) {}

Controller::Controller(const ParamSet& p, AwMode mode)
    : mode_(mode),
      model_(p.robot),
      design_(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2),
      Ts_(p.controller.Ts),
      vff_(p.controller.velocity_feedforward),
      aff_(p.controller.acceleration_feedforward),
      torqueMode_(p.saturation.mode == SaturationMode::Torque),
      umaxStatic_(p.saturation.u_max[0], p.saturation.u_max[1]) {
  for (auto& f : kpos_)
    f = DiscreteFilter(discretize(design_.Kpos(), Ts_, p.controller.discretization));
  vloop_ = makeVelocityLoop(mode, design_, p.anti_windup, Ts_, p.controller.discretization);
}

void Controller::reset() {
  for (auto& f : kpos_) f.reset();
  vloop_->reset();
}

Controller::Terms Controller::terms(const Kinematics& k, const Vec2& qd) const {
  Terms t;
  t.aE = model_.accelerationBias(k, qd);
  t.M = model_.massMatrix(k);
  t.Cqd = model_.coriolisVector(k, qd, t.aE);
  t.eta = model_.gravityVector(k);
  return t;
}

Vec2 Controller::linearize(const Kinematics& k, const Terms& t, const Vec2& v) {
  // eq. (9): tau = G^-1 M^_x v + G^-1 xi_x, xi_x = C^_x xdot + eta^_x. With eq. (8b),
  // G^-1 M_x = M_q J^-1 and G^-1 C_x xdot = C_q qd - M_q J^-1 Jdot qd, so
  // tau = M_q J^-1 (v - Jdot qd) + C_q qd + eta_q.
  const Vec2 qdd = k.Jinv * (v - t.aE);
  return t.M * qdd + t.Cqd + t.eta;
}

Vec2 Controller::linearize(const Kinematics& k, const Vec2& qd, const Vec2& v) const {
  return linearize(k, terms(k, qd), v);
}

Vec2 Controller::torqueBound(const Kinematics& k, const Terms& t, const Vec2& w) const {
  const Mat2 A = t.M * k.Jinv;  // tau = A u + b
  const Vec2 b = linearize(k, t, Vec2::Zero());
  const auto& tmax = model_.params().tau_max;
  double s = 1e300;
  for (int j = 0; j < 2; ++j) {
    const double den = std::abs(A(j, 0)) * w[0] + std::abs(A(j, 1)) * w[1];
    if (den > 0) s = std::min(s, (tmax[j] - std::abs(b[j])) / den);
  }
  s = std::max(s, 1e-3);
  return s * w;
}

Vec2 Controller::torqueBound(const Kinematics& k, const Vec2& qd, const Vec2& w) const {
  return torqueBound(k, terms(k, qd), w);
}

ControllerOutput Controller::step(const Reference& ref, const Vec2& q, const Vec2& qd) {
  ControllerOutput o;
  if (!model_.kinematics(q, o.kin)) {
    o.ok = false;
    return o;
  }
  o.x = o.kin.E;
  o.xd = o.kin.J * qd;
  finish(ref, o, qd);
  return o;  // NRVO: o is built in the caller's object
}

ControllerOutput Controller::step(const Reference& ref, const Vec2& q, const Vec2& qd,
                                  const Kinematics& atQ) {
  (void)q;  // atQ.q == q
  ControllerOutput o;
  o.kin = atQ;
  o.x = o.kin.E;
  o.xd = o.kin.J * qd;
  finish(ref, o, qd);
  return o;  // NRVO: o is built in the caller's object
}

ControllerOutput Controller::stepCartesian(const Reference& ref, const Vec2& x, const Vec2& xd,
                                           const Vec2& q, const Vec2& qd) {
  ControllerOutput o;
  if (!model_.kinematics(q, o.kin)) {
    o.ok = false;
    return o;
  }
  o.x = x;
  o.xd = xd;
  finish(ref, o, qd);
  return o;  // NRVO: o is built in the caller's object
}

void Controller::finish(const Reference& ref, ControllerOutput& o, const Vec2& qd) {
  // Position loop (eq. 11): xdot_cmd = xdot_ref + K_pos (x_ref - x).
  VelocityLoopInput in;
  for (int i = 0; i < 2; ++i) {
    o.xd_cmd[i] = (vff_ ? ref.xd[i] : 0.0) + kpos_[i].step(ref.x[i] - o.x[i]);
    in.e[i] = o.xd_cmd[i] - o.xd[i];
  }
  in.a_ff = aff_ ? ref.xdd : Vec2::Zero();
  in.xd_ref = ref.xd;
  // The model's terms at (q, qd), once for eq. (24) and eq. (9).
  const Terms t = terms(o.kin, qd);
  in.u_max = torqueMode_ ? torqueBound(o.kin, t, umaxStatic_) : umaxStatic_;
  const VelocityLoopOutput vo = vloop_->step(in);
  o.u = vo.u;
  o.v = vo.v;
  o.k = vo.k;
  o.gamma = vo.gamma;
  o.u_max = in.u_max;
  o.tau = linearize(o.kin, t, o.v);  // eq. (9) with the saturated v
  o.ok = std::isfinite(o.tau.sum()) && std::isfinite(o.u.sum());
}

}  // namespace fivebar
