#pragma once
// The parameter set: everything one run needs (robot, controller, anti-windup, saturation,
// scenario, plant, simulation), as plain values. Every field is described once, in the schema
// (core/params/schema.cpp: path, type, unit, default, bounds, equation, meaning); validation,
// JSON, get/set by dotted path, the exports' units, the studio's widgets and
// docs/parameters.md's tables all come from that table. The options are enums, each with one
// name table (core/params/enums.hpp), so that the 4 kHz loop compares enums, not strings.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/model/robot_params.hpp"
#include "core/params/enums.hpp"

namespace fivebar {

inline constexpr int kParamFormatVersion = 1;

struct ControllerParams {
  double D = 0.70710678118654752;  ///< damping of the cascade (eq. 12)
  double T_el = 1e-3;              ///< inverter delay assumed by the design (s), eq. (10)
  double Ts = 2.5e-4;              ///< controller sample time (s)
  Discretization discretization = Discretization::Tustin;
  bool velocity_feedforward = true;      ///< xdot_ref into the velocity loop
  bool acceleration_feedforward = true;  ///< xddot_ref into u
};

/// Anti-windup strategies (selected by name, core/control/anti_windup).
struct AntiWindupParams {
  AwMode mode = AwMode::Awca;
  double T1 = 7e-3;     ///< eq. (14)
  double T2 = 1.75e-3;  ///< eq. (14), 0 < T2 < T1
  /// gamma while the reference rests (eq. 18 footnote): zero (the paper) or the last direction
  /// of motion.
  GammaRest gamma_rest = GammaRest::Last;
  /// Which axis is k when both saturate: the largest |u_i|/u_max,i (overload) or the largest
  /// |xdot_ref,i| (dominant).
  KSelect k_select = KSelect::Overload;
  double gamma_max =
      10.0;           ///< |gamma(i,k)| is clipped to this (eq. 18 blows up as xdot_k,ref -> 0)
  double T_t = 7e-3;  ///< tracking time constant of back-calculation (s)
};

struct SaturationParams {
  std::array<double, 2> u_max{25.0, 25.0};  ///< per-axis bound in the linear framework (m/s^2)
  /// static: u_max as given; torque: eq. (24), the largest box s * u_max that keeps every
  /// torque within tau_max at the current state (u_max then only gives the box's shape).
  SaturationMode mode = SaturationMode::Static;
};

/// One segment of a scenario (C^2-continuous references).
struct SegmentSpec {
  SegmentType type = SegmentType::Line;
  Vec2 to = Vec2::Zero();      ///< line: end point (m)
  Vec2 center = Vec2::Zero();  ///< arc: centre (m); the arc starts at the current point
  double angle = 0;            ///< arc: signed swept angle (rad), positive counter-clockwise
  double duration = 0;         ///< s (for motions: if 0, derived from peak_accel)
  double peak_accel = 0;       ///< m/s^2: peak |xddot_ref| of the dominant axis, if duration = 0
  ProfileKind profile = ProfileKind::Quintic;

  bool operator==(const SegmentSpec&) const = default;
};

struct ScenarioParams {
  ScenarioKind builtin = ScenarioKind::Paper;  ///< custom: `start` and `segments`
  std::string file;  ///< a scenario file (overrides builtin when set; io inlines it before a run)
  Vec2 start{0.10, 0.25};             ///< custom: start point (m)
  std::vector<SegmentSpec> segments;  ///< custom
  /// Multiplies every motion's peak acceleration (the overload) by this factor: durations
  /// scale by 1/sqrt(speed_factor).
  double speed_factor = 1.0;

  /// Field by field (a NaN is equal to nothing): the same reference trajectory when equal.
  bool operator==(const ScenarioParams&) const = default;
};

/// Plant differences from the controller's model (the controller keeps the nominal model).
struct MismatchParams {
  double payload = 0;           ///< extra mass at E (kg)
  double crank_mass_scale = 1;  ///< factor on the crank point masses
  double rod_mass_scale = 1;    ///< factor on the rod point masses
  double rotor_inertia_scale = 1;
  double viscous_active = 0;   ///< N m s/rad on the motors (bullet)
  double coulomb_active = 0;   ///< N m on the motors (bullet)
  double viscous_passive = 0;  ///< N m s/rad on the elbows (bullet)
  double coulomb_passive = 0;  ///< N m on the elbows (bullet)
};

struct PlantParams {
  PlantType type = PlantType::Model;
  double T_el = 1e-3;  ///< the drives' real inverter delay (s)
  int substeps = 1;    ///< integrator sub-steps per controller sample
  MismatchParams mismatch;
};

struct SimulationParams {
  double diverge_error = 0.25;     ///< |x - x_ref| beyond this (m) is divergence
  double settle_tolerance = 1e-4;  ///< cycle time: within this distance of the end point (m)
  double t_end = 0;                ///< 0: the scenario's own duration
};

/// The path-speed governor (docs/governor.md): the reference runs along the same path at a
/// governed path time tau(t), tau_dot = sdot in [sdot_min, 1], |sddot| <= sddot_max.
struct GovernorParams {
  bool enabled = false;  ///< false: the reference runs at its nominal timing (today's runs)
  GovernorMethod method = GovernorMethod::Lookahead;
  /// lookahead: the share of u_max kept for the feedback; the governed x''(tau) sdot^2 +
  /// x'(tau) sddot stays within (1 - reserve) u_max on the motions whose nominal reference
  /// leaves the u_max box (the others keep their timing).
  double reserve = 0.2;
  double sddot_max = 20;   ///< |d sdot / dt| bound (1/s): sdot is C0, the reference C1
  double sdot_min = 0.05;  ///< the slowest path speed (bounds the run's length)
  /// online: the path speed lowered by gain_sat per unit of saturation depth
  /// max_i |u_i| / u_max,i - 1 of the last sample ...
  double gain_sat = 4;
  /// ... and by gain_err per metre of position error |x_ref - x| beyond error_free (only once
  /// the loop has saturated, until sdot is back at 1).
  double gain_err = 2000;
  double error_free = 1e-4;  ///< m
  bool operator==(const GovernorParams&) const = default;
};

struct ParamSet {
  int version = kParamFormatVersion;
  RobotParams robot;
  ControllerParams controller;
  AntiWindupParams anti_windup;
  SaturationParams saturation;
  ScenarioParams scenario;
  PlantParams plant;
  SimulationParams simulation;
  GovernorParams governor;
};

/// The modes of the paper's Fig. 14 and the classical alternatives, in their table's order.
const std::vector<AwMode>& allModes();

/// Validates every field against the schema's bounds, static and cross-field (throws ParamError
/// naming the field, the bound and the value).
void validate(const ParamSet& p);

/// The robot the plant really is: nominal robot with the mismatch applied.
RobotParams plantRobot(const ParamSet& p);

}  // namespace fivebar
