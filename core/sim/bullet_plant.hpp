#pragma once
// The FIVEBAR as a Bullet Featherstone multibody (double precision): an independent check of
// the analytic model of core/model/fivebar (kinematics eq. 1-2, discrete-mass dynamics eq. 4-7)
// and a plant with what that model lacks (joint friction, a payload, mass errors).
//
// The mechanism is one fixed-base btMultiBody with two branches, crank_i -> rod_i (revolute
// joints about z: the motor at A_i, the passive elbow at B_i), and the loop is closed at E by a
// point-to-point constraint between the two rod tips. Each link is a rigid body whose mass,
// centre of mass and planar inertia are aggregated from the point masses of RobotParams (eq. 5b),
// so that with the default BulletSettings the Bullet bodies have the mass matrix of
// FiveBar::massMatrix. Bullet integrates with semi-implicit Euler (velocities first, then
// positions) and keeps the loop closed with an impulse-based solver: the differences to
// ModelPlant's RK4 measure both integrators (see tests/sim/bullet_plant_test.cpp).

#include <memory>
#include <string>

#include "core/sim/plant.hpp"

namespace fivebar {

/// What the Bullet plant adds to the nominal robot. Everything is off (zero) by default, so the
/// Bullet plant then reproduces the analytic model; the controller always keeps the nominal model.
///
/// Friction acts on each joint as tau_f = -viscous qd - coulomb tanh(qd / coulomb_velocity): a
/// smoothed Coulomb law (the tanh reaches 76 % of the full Coulomb torque at qd =
/// coulomb_velocity), so that the friction torque is continuous through qd = 0. It is evaluated
/// explicitly at the start of every Bullet step, which is stable as long as
/// h (viscous + coulomb / coulomb_velocity) stays well below the smallest link inertia about its
/// joint (about 1e-2 kg m^2 for the default robot; h = the Bullet step).
/// On the motor joints qd is the motor rate dq_i/dt; on the passive elbows it is the rate of the
/// rod relative to the crank, d(theta_i - q_i)/dt.
struct BulletSettings {
  double motor_viscous = 0;        ///< viscous friction of each motor joint (N m s/rad), >= 0
  double motor_coulomb = 0;        ///< Coulomb friction of each motor joint (N m), >= 0
  double passive_viscous = 0;      ///< viscous friction of each passive elbow (N m s/rad), >= 0
  double passive_coulomb = 0;      ///< Coulomb friction of each passive elbow (N m), >= 0
  double coulomb_velocity = 0.01;  ///< smoothing rate v_eps of tanh(qd / v_eps) (rad/s), > 0
  double payload = 0;              ///< extra point mass at E (kg), >= 0
  /// Relative errors of the real masses: each point mass on a crank (Body::Crank) is
  /// (1 + crank_mass_error) times its nominal value, each point mass on a rod (Body::Rod)
  /// (1 + rod_mass_error) times; the tool (Body::EndEffector) is unchanged (see payload).
  /// Each > -1.
  double crank_mass_error = 0;
  double rod_mass_error = 0;
  double rotor_inertia_error = 0;  ///< real rotor inertia = (1 + error) I_m, > -1
  /// Bullet's projected Gauss-Seidel solver for the loop closure: at most solver_iterations
  /// sweeps per step (>= 1), fewer once a sweep changes the constraint impulses by less than
  /// solver_tolerance (N s, absolute, >= 0; 0 = always all sweeps). The constraint couples two
  /// rows (x and y at E) and Gauss-Seidel converges on them linearly, at a rate set by the pose
  /// and the mass distribution: 20 fixed sweeps leave relative errors of 6e-9 to 4e-6 in the
  /// accelerations of one step of the default robot (from rest, 1 N m), up to 6e-3 for other mass
  /// distributions; a tolerance of 1e-12 N s brings them all to about 1e-10. What one step leaves
  /// unsolved is caught up in the next, so the motion depends on this far less than single
  /// accelerations do (the open-loop 10 cm move of the tests: 5 fixed sweeps and the default
  /// agree to 3.4e-9 m).
  int solver_iterations = 100;
  double solver_tolerance = 1e-12;
  /// Error reduction parameter of the loop-closure constraint (Bullet's m_erp): the fraction of
  /// the position gap at E corrected in one step, in [0, 1]. The velocity-level constraint lets
  /// the tips drift apart by O(h^2 v^2 / l) per step (second order); the gap settles where the
  /// correction balances that drift, at about drift / erp: 1e-8 m at 0.3 m/s and 4 kHz with 0.8,
  /// four times less than with Bullet's default 0.2. The paths hardly depend on it (the 10 cm
  /// move with 0.2 and with 0.8: 1e-8 m apart).
  double erp = 0.8;

  /// Throws ParamError naming the field ("bullet.payload", ...) when a value is out of its domain.
  void validate() const;
};

/// The gap at E above which the Bullet plant reports that the loop came apart (m).
inline constexpr double kBulletMaxLoopGap = 1e-4;

class BulletPlant final : public Plant {
 public:
  /// `robot` is the nominal robot; `bullet` adds the mismatch. Throws ParamError for bad
  /// settings (plant.T_el < 0, plant.substeps < 1, or any BulletSettings field).
  BulletPlant(FiveBar robot, PlantSettings settings, BulletSettings bullet = {});
  ~BulletPlant() override;
  BulletPlant(const BulletPlant&) = delete;
  BulletPlant& operator=(const BulletPlant&) = delete;

  std::string name() const override { return "bullet"; }
  bool takesTorque() const override { return true; }
  /// At rest at the inverse-kinematics pose of E, the inverter at zero torque. Throws
  /// KinematicsError when E is out of reach.
  void reset(const Vec2& E) override;
  /// Start from motor angles q, motor rates qd and inverter torque tau. The passive joints follow
  /// from the kinematics: coordinate theta_i - q_i (FiveBar::passiveAngles), rate
  /// Jp_i qd - qd_i (FiveBar::passiveJacobian). Throws KinematicsError when the rods cannot meet.
  void setState(const Vec2& q, const Vec2& qd, const Vec2& tau = Vec2::Zero());
  /// PlantSettings::substeps Bullet steps of Ts / substeps with cmd.tau held. Each step: the
  /// torque limit at the inverter input, the inverter lag T_el integrated exactly, friction, then
  /// one Bullet step. Throws ParamError when Ts is not > 0.
  void step(const PlantCommand& cmd, double Ts) override;
  /// q, qd: the motor joints (encoders). x, xd: the tip of rod 0, where the end-effector mass
  /// sits, from Bullet's link frames. loop_gap: the largest distance between the two rod tips over
  /// the Bullet steps of the last sample; ok = false once it exceeded kBulletMaxLoopGap.
  const PlantOutput& output() const override { return out_; }

  const FiveBar& robot() const { return robot_; }
  const PlantSettings& settings() const { return set_; }
  /// Passive joint coordinates theta_i - q_i (rad) and their rates (rad/s), as Bullet has them.
  Vec2 passiveAngles() const;
  Vec2 passiveRates() const;

 private:
  struct Bodies;  // the Bullet world and its objects (core/sim/bullet_plant.cpp)
  void updateOutput(double gap);

  FiveBar robot_;
  PlantSettings set_;
  BulletSettings bset_;
  std::unique_ptr<Bodies> b_;
  Vec2 tau_ = Vec2::Zero();  // inverter output (N m)
  PlantOutput out_;
};

}  // namespace fivebar
