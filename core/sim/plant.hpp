#pragma once
// The plant interface: what the controller drives and what the encoders give back.
// Implementations: IdealPlant (eq. 10, decoupled Cartesian axes), ModelPlant (the nonlinear
// robot of eq. 5a with the inverter lag), BulletPlant (a Bullet multibody, core/sim/bullet_plant).

#include <memory>
#include <string>

#include "core/model/fivebar.hpp"

namespace fivebar {

/// The command held over one controller sample.
struct PlantCommand {
  Vec2 u = Vec2::Zero();    ///< Cartesian acceleration command of the linear framework (eq. 9, 10)
  Vec2 tau = Vec2::Zero();  ///< motor torque command (N m), from eq. (9)
};

/// What a plant reports after a step. Encoders: q, qd. Truth (for metrics and plots): x, xd.
struct PlantOutput {
  Vec2 q = Vec2::Zero(), qd = Vec2::Zero();  ///< motor angles (rad) and velocities (rad/s)
  Vec2 x = Vec2::Zero(), xd = Vec2::Zero();  ///< end effector position (m) and velocity (m/s)
  Vec2 tau = Vec2::Zero();                   ///< torque acting at the motors (N m)
  double loop_gap = 0;                       ///< kinematic loop-closure gap (m), Bullet only
  bool ok = true;                            ///< false once the plant left its valid domain
  std::string error;                         ///< why, when !ok
};

/// Settings of the plant's actuators and integration.
struct PlantSettings {
  double T_el = 1e-3;  ///< inverter delay (first-order lag) of the real drives (s), eq. (10)
  int substeps = 1;    ///< integrator sub-steps per controller sample
};

class Plant {
 public:
  virtual ~Plant() = default;
  virtual std::string name() const = 0;
  /// True when the plant is driven by PlantCommand::tau (joint plants), false when by u (ideal).
  virtual bool takesTorque() const = 0;
  /// Start at rest at the configuration with end effector E (m).
  virtual void reset(const Vec2& E) = 0;
  /// Integrate over Ts with the command held (zero-order hold).
  virtual void step(const PlantCommand& cmd, double Ts) = 0;
  virtual const PlantOutput& output() const = 0;
  /// The plant's own kinematics, when its robot has the geometry of `geometry` (a controller's
  /// model): the controller need not compute them again. Null otherwise. The pointer stays
  /// valid for the plant's life and holds the kinematics at output().q while output().ok.
  virtual const Kinematics* kinematicsFor(const RobotParams& geometry) const {
    (void)geometry;
    return nullptr;
  }
};

}  // namespace fivebar
