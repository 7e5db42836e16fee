#include "core/sim/model_plant.hpp"

#include <algorithm>
#include <cmath>

namespace fivebar {

// ---- ModelPlant --------------------------------------------------------------------------------

ModelPlant::ModelPlant(FiveBar robot, PlantSettings settings)
    : robot_(std::move(robot)), set_(settings) {}

void ModelPlant::reset(const Vec2& E) {
  setState(robot_.inverse(E), Vec2::Zero(), Vec2::Zero());
}

void ModelPlant::setState(const Vec2& q, const Vec2& qd, const Vec2& tau) {
  s_ = {q, qd, tau};
  out_ = PlantOutput{};
  updateOutput();
}

namespace {

/// (qd, qdd, taud) at state s whose kinematics k is already computed; tc is the torque command
/// after the torque limit.
inline void derivativeAt(const FiveBar& robot, const Kinematics& k, const ModelPlant::State& s,
                         const Vec2& tc, double T_el, ModelPlant::State& ds) noexcept {
  ds.q = s.qd;
  ds.qd = robot.forwardDynamics(k, s.qd, s.tau);  // eq. (5a)
  ds.tau = (tc - s.tau) / T_el;                   // inverter lag, torque limit at its input
}

inline Vec2 limitTorque(const FiveBar& robot, const Vec2& tau_cmd) {
  const auto& tmax = robot.params().tau_max;
  return Vec2(std::clamp(tau_cmd[0], -tmax[0], tmax[0]), std::clamp(tau_cmd[1], -tmax[1], tmax[1]));
}

constexpr const char* kLeftWorkspace =
    "model plant: the mechanism left its workspace (direct kinematics failed)";

}  // namespace

bool ModelPlant::derivative(const State& s, const Vec2& tau_cmd, State& ds) const noexcept {
  Kinematics k;
  if (!robot_.kinematics(s.q, k)) return false;
  derivativeAt(robot_, k, s, limitTorque(robot_, tau_cmd), set_.T_el, ds);
  return true;
}

void ModelPlant::step(const PlantCommand& cmd, double Ts) {
  if (!out_.ok) return;
  const int n = std::max(1, set_.substeps);
  const double h = Ts / n;
  const Vec2 tc = limitTorque(robot_, cmd.tau);
  const auto add = [](const State& a, const State& d, double c) {
    return State{a.q + c * d.q, a.qd + c * d.qd, a.tau + c * d.tau};
  };
  const auto leftWorkspace = [this] {
    out_.ok = false;
    out_.error = kLeftWorkspace;
  };
  // k_ always holds the kinematics at s_.q (setState, or the end of the previous sub-step): the
  // first RK4 stage reuses it, so each sub-step costs four kinematics evaluations. The order of
  // the work follows the data, not the textbook: stage 2's angles q + h/2 qd need no dynamics,
  // so their kinematics come before stage 1's dynamics; the new angles need k4.q = x4.qd only,
  // so the next kinematics come before stage 4's dynamics. Each value is computed by the same
  // operations as in the textbook order (bit for bit); only independent work is interleaved.
  bool atQ = true;  // the kinematics in k_ succeeded
  for (int i = 0; i < n; ++i) {
    if (!atQ) return leftWorkspace();
    State k1, k2, k3, k4, x2, x3, x4;
    Kinematics kin, kin4;
    x2.q = s_.q + (h / 2) * s_.qd;  // = add(s_, k1, h / 2).q: k1.q = s_.qd
    bool ok = robot_.kinematics(x2.q, kin);
    derivativeAt(robot_, k_, s_, tc, set_.T_el, k1);
    if (!ok) return leftWorkspace();
    x2.qd = s_.qd + (h / 2) * k1.qd;
    x2.tau = s_.tau + (h / 2) * k1.tau;
    derivativeAt(robot_, kin, x2, tc, set_.T_el, k2);
    x3 = add(s_, k2, h / 2);
    if (!robot_.kinematics(x3.q, kin)) return leftWorkspace();
    derivativeAt(robot_, kin, x3, tc, set_.T_el, k3);
    x4 = add(s_, k3, h);
    if (!robot_.kinematics(x4.q, kin4)) return leftWorkspace();
    s_.q += h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + x4.qd);  // k4.q = x4.qd
    atQ = robot_.kinematics(s_.q, k_);  // the next sub-step's first stage, or the output's
    derivativeAt(robot_, kin4, x4, tc, set_.T_el, k4);
    s_.qd += h / 6 * (k1.qd + 2 * k2.qd + 2 * k3.qd + k4.qd);
    s_.tau += h / 6 * (k1.tau + 2 * k2.tau + 2 * k3.tau + k4.tau);
  }
  setOutput(atQ);
}

void ModelPlant::updateOutput() {
  setOutput(robot_.kinematics(s_.q, k_));
}

void ModelPlant::setOutput(bool kinematicsOk) {
  out_.q = s_.q;
  out_.qd = s_.qd;
  out_.tau = s_.tau;
  if (!kinematicsOk || !std::isfinite(s_.qd.sum())) {
    out_.ok = false;
    out_.error = kLeftWorkspace;
    return;
  }
  out_.x = k_.E;
  out_.xd = k_.J * s_.qd;
}

// ---- IdealPlant --------------------------------------------------------------------------------

IdealPlant::IdealPlant(FiveBar robot, PlantSettings settings)
    : robot_(std::move(robot)), set_(settings) {}

void IdealPlant::reset(const Vec2& E) {
  setState(E, Vec2::Zero(), Vec2::Zero());
}

void IdealPlant::setState(const Vec2& x, const Vec2& xd, const Vec2& xdd) {
  x_ = x;
  xd_ = xd;
  xdd_ = xdd;
  out_ = PlantOutput{};
  updateOutput();
}

void IdealPlant::step(const PlantCommand& cmd, double Ts) {
  if (!out_.ok) return;
  // Exact solution of T x''' + x'' = u over Ts with u held: a(t) = u + (a0 - u) e^(-t/T).
  const double T = set_.T_el;
  const double e = std::exp(-Ts / T);
  for (int i = 0; i < 2; ++i) {
    const double u = cmd.u[i], a0 = xdd_[i];
    const double da = a0 - u;
    x_[i] += xd_[i] * Ts + 0.5 * u * Ts * Ts + da * T * (Ts - T * (1 - e));
    xd_[i] += u * Ts + da * T * (1 - e);
    xdd_[i] = u + da * e;
  }
  tau_ = cmd.tau;
  updateOutput();
}

void IdealPlant::updateOutput() {
  out_.x = x_;
  out_.xd = xd_;
  out_.tau = tau_;
  Vec2 q;
  Kinematics k;
  if (!std::isfinite(x_.sum() + xd_.sum()) || !robot_.tryInverse(x_, q) ||
      !robot_.kinematics(q, k)) {
    out_.ok = false;
    out_.error = "ideal plant: the end effector left the workspace";
    return;
  }
  out_.q = q;
  out_.qd = k.Jinv * xd_;
}

}  // namespace fivebar
