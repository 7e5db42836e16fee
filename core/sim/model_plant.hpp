#pragma once
// The nonlinear FIVEBAR as the plant: eq. (5a) with f_ext = 0, the inverter lag
// T_el taud = sat(tau_cmd, tau_max) - tau (eq. 10's delay, in joint space), RK4 sub-steps.

#include "core/sim/plant.hpp"

namespace fivebar {

class ModelPlant final : public Plant {
 public:
  ModelPlant(FiveBar robot, PlantSettings settings);
  std::string name() const override { return "model"; }
  bool takesTorque() const override { return true; }
  void reset(const Vec2& E) override;
  /// Start from an explicit state (q, qd) with the inverter at torque tau.
  void setState(const Vec2& q, const Vec2& qd, const Vec2& tau = Vec2::Zero());
  void step(const PlantCommand& cmd, double Ts) override;
  const PlantOutput& output() const override { return out_; }
  const Kinematics* kinematicsFor(const RobotParams& geometry) const override {
    return robot_.sameGeometry(geometry) ? &k_ : nullptr;
  }
  const FiveBar& robot() const { return robot_; }

  /// State derivative (q, qd, tau) -> (qd, qdd, taud) for a torque command held: RK4's f.
  struct State {
    Vec2 q, qd, tau;
  };
  bool derivative(const State& s, const Vec2& tau_cmd, State& ds) const noexcept;

 private:
  void updateOutput();
  /// The output at s_, with the kinematics at s_.q already in k_ (kinematicsOk: they succeeded).
  void setOutput(bool kinematicsOk);
  FiveBar robot_;
  PlantSettings set_;
  State s_{Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};
  Kinematics k_;
  PlantOutput out_;
};

/// The linearized robot of eq. (10): per Cartesian axis T_el x''' + x'' = u, integrated exactly
/// (zero-order hold). The motor angles it reports come from inverse kinematics.
class IdealPlant final : public Plant {
 public:
  IdealPlant(FiveBar robot, PlantSettings settings);
  std::string name() const override { return "ideal"; }
  bool takesTorque() const override { return false; }
  void reset(const Vec2& E) override;
  void setState(const Vec2& x, const Vec2& xd, const Vec2& xdd = Vec2::Zero());
  void step(const PlantCommand& cmd, double Ts) override;
  const PlantOutput& output() const override { return out_; }
  const Vec2& acceleration() const { return xdd_; }

 private:
  void updateOutput();
  FiveBar robot_;
  PlantSettings set_;
  Vec2 x_ = Vec2::Zero(), xd_ = Vec2::Zero(), xdd_ = Vec2::Zero();
  Vec2 tau_ = Vec2::Zero();
  PlantOutput out_;
};

}  // namespace fivebar
