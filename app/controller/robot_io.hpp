#pragma once
// The robot behind the controller: what a hardware adapter implements (docs/controller.md).
// The control loop calls, once per cycle and from its real-time thread only:
//   read(q, qd)  the encoder angles (rad) and velocities (rad/s) of the two motors,
//   write(tau)   the torque command (N m) for the coming cycle (zero-order hold).
// Neither call may block for more than a small fraction of the cycle, allocate or throw.

#include <memory>
#include <string>

#include "core/model/fivebar.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/plant.hpp"
#include "core/sim/plant_factory.hpp"

namespace fivebar::controller {

class RobotIo {
 public:
  virtual ~RobotIo() = default;
  /// The measured joint state at the start of the cycle.
  virtual void read(Vec2& q, Vec2& qd) = 0;
  /// The torque command for this cycle. Zero disables the drives' effect (idle, fault).
  virtual void write(const Vec2& tau) = 0;
  /// False once the robot reports a fault (drive error, simulation left its domain).
  virtual bool ok() const = 0;
  /// Why !ok().
  virtual std::string error() const = 0;
  /// "simulated" or "hardware" (WELCOME robot.plant).
  virtual std::string kind() const = 0;
  /// Simulators only: put the robot at rest with its end effector at E (m); a hardware
  /// adapter returns false (the robot must be moved there by the controller).
  virtual bool placeAt(const Vec2& /*E*/) { return false; }
};

/// A plant of the engine (core/sim: "model" or "bullet") stepped by write() over one Ts.
class SimulatedRobotIo final : public RobotIo {
 public:
  SimulatedRobotIo(const ParamSet& p, const std::string& type, double Ts)
      : plant_(makePlant(p, parseEnum<PlantType>(type, "--plant"))), Ts_(Ts) {}
  void read(Vec2& q, Vec2& qd) override {
    const PlantOutput& o = plant_->output();
    q = o.q;
    qd = o.qd;
  }
  void write(const Vec2& tau) override { plant_->step({Vec2::Zero(), tau}, Ts_); }
  bool ok() const override { return plant_->output().ok; }
  std::string error() const override { return plant_->output().error; }
  std::string kind() const override { return "simulated"; }
  bool placeAt(const Vec2& E) override {
    plant_->reset(E);
    return true;
  }
  const Plant& plant() const { return *plant_; }

 private:
  std::unique_ptr<Plant> plant_;
  double Ts_;
};

}  // namespace fivebar::controller
