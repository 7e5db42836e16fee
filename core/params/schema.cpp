// The schema's table: every field of a parameter set, once. See schema.hpp.
#include "core/params/schema.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <type_traits>

#include "core/common/error.hpp"
#include "core/params/param_json.hpp"
#include "core/params/schema_rows.hpp"

namespace fivebar {

const std::vector<AwMode>& allModes() {
  static const std::vector<AwMode> m = enumValues<AwMode>();
  return m;
}

std::string numberText(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

const char* typeName(FieldType t) {
  switch (t) {
    case FieldType::Number:
      return "number";
    case FieldType::Integer:
      return "integer";
    case FieldType::Flag:
      return "flag";
    case FieldType::Pair:
      return "pair";
    case FieldType::IntPair:
      return "integer pair";
    case FieldType::Point:
      return "point";
    case FieldType::PointPair:
      return "two points";
    case FieldType::Enum:
      return "enum";
    case FieldType::String:
      return "string";
    case FieldType::List:
      return "list";
  }
  return "?";
}

std::string FieldSpec::boundText() const {
  const std::string u = unit.empty() ? "" : " " + unit;
  switch (type) {
    case FieldType::Enum: {
      std::string s = "one of ";
      for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
      return s;
    }
    case FieldType::Flag:
      return "true or false";
    case FieldType::String:
      return "a string";
    case FieldType::List:
      return "a list";
    case FieldType::Point:
    case FieldType::PointPair:
      if (std::isinf(lo) && std::isinf(hi)) return "finite";
      return "each coordinate in [" + numberText(lo) + ", " + numberText(hi) + "]" + u;
    case FieldType::Integer:
    case FieldType::IntPair:
      if (!allowed.empty()) {
        const bool sign = std::any_of(allowed.begin(), allowed.end(), [](int a) { return a < 0; });
        std::string s;
        for (size_t i = 0; i < allowed.size(); ++i)
          s += (i ? " or " : "") + std::string(sign && allowed[i] > 0 ? "+" : "") +
               std::to_string(allowed[i]);
        return s;
      }
      [[fallthrough]];
    case FieldType::Number:
    case FieldType::Pair: {
      const bool loInf = std::isinf(lo), hiInf = std::isinf(hi);
      if (nonzeroLo > 0)  // 0 means "not given"
        return "0, or in [" + numberText(nonzeroLo) + ", " + numberText(hi) + "]" + u;
      if (loInf && hiInf) return "finite";
      if (hiInf) return (loOpen ? "> " : ">= ") + numberText(lo) + u;
      if (loInf) return (hiOpen ? "< " : "<= ") + numberText(hi) + u;
      return "in " + std::string(loOpen ? "(" : "[") + numberText(lo) + ", " + numberText(hi) +
             (hiOpen ? ")" : "]") + u;
    }
  }
  return "";
}

bool FieldSpec::inBounds(double v) const {
  if (!std::isfinite(v)) return false;
  if (type == FieldType::Integer || type == FieldType::IntPair) {
    if (!allowed.empty())
      return std::find(allowed.begin(), allowed.end(), static_cast<int>(v)) != allowed.end();
  }
  if (loOpen ? !(v > lo) : !(v >= lo)) return false;
  if (hiOpen ? !(v < hi) : !(v <= hi)) return false;
  if (nonzeroLo > 0 && v != 0 && !(std::abs(v) >= nonzeroLo)) return false;
  return true;
}

namespace schema_detail {
namespace {

using nlohmann::json;

// ---- C++ type <-> field type and JSON ---------------------------------------------------------

template <class V>
constexpr FieldType typeOf() {
  if constexpr (std::is_same_v<V, double>)
    return FieldType::Number;
  else if constexpr (std::is_same_v<V, int>)
    return FieldType::Integer;
  else if constexpr (std::is_same_v<V, bool>)
    return FieldType::Flag;
  else if constexpr (std::is_same_v<V, std::string>)
    return FieldType::String;
  else if constexpr (std::is_same_v<V, std::array<double, 2>>)
    return FieldType::Pair;
  else if constexpr (std::is_same_v<V, std::array<int, 2>>)
    return FieldType::IntPair;
  else if constexpr (std::is_same_v<V, Vec2>)
    return FieldType::Point;
  else if constexpr (std::is_same_v<V, std::array<Vec2, 2>>)
    return FieldType::PointPair;
  else if constexpr (std::is_enum_v<V>)
    return FieldType::Enum;
  else
    return FieldType::List;
}

template <class V>
json toJ(const V& v) {
  if constexpr (std::is_same_v<V, Vec2>)
    return json::array({v.x(), v.y()});
  else if constexpr (std::is_same_v<V, std::array<Vec2, 2>>)
    return json::array({toJ(v[0]), toJ(v[1])});
  else if constexpr (std::is_same_v<V, std::array<double, 2>> ||
                     std::is_same_v<V, std::array<int, 2>>)
    return json::array({v[0], v[1]});
  else if constexpr (std::is_enum_v<V>)
    return json(name(v));
  else if constexpr (std::is_same_v<V, std::vector<PointMass>>) {
    json a = json::array();
    for (const PointMass& m : v) a.push_back(massToJson(m));
    return a;
  } else if constexpr (std::is_same_v<V, std::vector<SegmentSpec>>) {
    json a = json::array();
    for (const SegmentSpec& s : v) a.push_back(segmentToJson(s));
    return a;
  } else
    return json(v);
}

/// From JSON already normalized by readJson.
template <class V>
void fromJ(const json& j, V& out, const std::string& field) {
  if constexpr (std::is_same_v<V, Vec2>)
    out = Vec2(j[0].get<double>(), j[1].get<double>());
  else if constexpr (std::is_same_v<V, std::array<Vec2, 2>>) {
    fromJ(j[0], out[0], field);
    fromJ(j[1], out[1], field);
  } else if constexpr (std::is_same_v<V, std::array<double, 2>>)
    out = {j[0].get<double>(), j[1].get<double>()};
  else if constexpr (std::is_same_v<V, std::array<int, 2>>)
    out = {j[0].get<int>(), j[1].get<int>()};
  else if constexpr (std::is_enum_v<V>)
    out = parseEnum<V>(j.get<std::string>(), field);
  else if constexpr (std::is_same_v<V, std::vector<PointMass>>) {
    out.clear();
    for (size_t i = 0; i < j.size(); ++i)
      out.push_back(massFromJson(j[i], field + "[" + std::to_string(i) + "]"));
  } else if constexpr (std::is_same_v<V, std::vector<SegmentSpec>>) {
    out.clear();
    for (size_t i = 0; i < j.size(); ++i)
      out.push_back(segmentFromJson(j[i], field + "[" + std::to_string(i) + "]"));
  } else
    out = j.get<V>();
}

/// A row of owner T for the member reached by the chain M... (p.*M1.*M2...).
template <class T, auto... M>
Row<T> row(FieldSpec spec, std::function<bool(const T&)> written = {}) {
  using V = std::remove_cvref_t<decltype((std::declval<T&>().*....*M))>;
  Row<T> r;
  static_cast<FieldSpec&>(r) = std::move(spec);
  r.type = typeOf<V>();
  if constexpr (std::is_enum_v<V>) r.names = enumNames<V>();
  r.get = [](const T& o) { return toJ((o.*....*M)); };
  const std::string path = r.path;
  r.set = [path](T& o, const json& j) { fromJ(j, (o.*....*M), path); };
  r.written = written ? std::move(written) : [](const T&) { return true; };
  static const T defaults{};
  r.def = r.get(defaults);
  return r;
}

/// The shortest time constant or duration a field accepts: 1 us, the shortest controller.Ts.
/// (A denormal T2 = 5e-324 would pass "> 0" and break the discretization later.)
constexpr double kMinTimeConstant = 1e-6;
/// Every coordinate of a point (robot.A, scenario points) within +-1 km: the links are at most
/// 10 m, so this is far outside any workspace, and every length and angle computed from such
/// points stays finite.
constexpr double kMaxCoordinate = 1000;

// The meanings below are written for a user with the paper at hand; docs/parameters.md shows
// them (schemaMarkdown), the studio's tooltips quote them.
std::vector<Row<ParamSet>> buildParamRows() {
  using P = ParamSet;
  using R = RobotParams;
  using C = ControllerParams;
  using A = AntiWindupParams;
  using S = SaturationParams;
  using Sc = ScenarioParams;
  using Pl = PlantParams;
  using Mm = MismatchParams;
  using Si = SimulationParams;
  std::vector<Row<P>> v;
  // ---- robot (section II, eq. 1-8) ----
  v.push_back(row<P, &P::robot, &R::A>({.path = "robot.A",
                                        .unit = "m",
                                        .lo = -kMaxCoordinate,
                                        .hi = kMaxCoordinate,
                                        .equation = "eq. (1)-(2), Fig. 2",
                                        .meaning = "motor axes A_0, A_1"}));
  v.push_back(row<P, &P::robot, &R::crank>({.path = "robot.crank",
                                            .unit = "m",
                                            .lo = 1e-3,
                                            .hi = 10,
                                            .equation = "eq. (2)",
                                            .meaning = "proximal link lengths l1_i"}));
  v.push_back(row<P, &P::robot, &R::rod>({.path = "robot.rod",
                                          .unit = "m",
                                          .lo = 1e-3,
                                          .hi = 10,
                                          .equation = "eq. (2)",
                                          .meaning = "distal link lengths l2_i"}));
  v.push_back(row<P, &P::robot, &R::working_mode>(
      {.path = "robot.working_mode",
       .allowed = {1, -1},
       .equation = "inverse kinematics",
       .meaning = "elbow side of each leg; (+1, -1) puts both elbows outward"}));
  v.push_back(row<P, &P::robot, &R::assembly_mode>(
      {.path = "robot.assembly_mode",
       .allowed = {1, -1},
       .equation = "direct kinematics",
       .meaning = "which intersection of the rod circles E is; +1: E on the left of B_0 -> B_1 "
                  "(above the base)"}));
  v.push_back(
      row<P, &P::robot, &R::masses>({.path = "robot.masses",
                                     .minItems = 1,
                                     .equation = "eq. (5b), Fig. 2",
                                     .meaning = "discrete point masses m_j (elements below)"}));
  v.push_back(row<P, &P::robot, &R::I_m>({.path = "robot.I_m",
                                          .unit = "kg m^2",
                                          .lo = 0,
                                          .hi = 100,
                                          .equation = "eq. (5b): diag{I_m, I_m}",
                                          .meaning = "rotor inertia of each motor"}));
  v.push_back(row<P, &P::robot, &R::tau_max>(
      {.path = "robot.tau_max",
       .unit = "N m",
       .lo = 1e-6,
       .hi = 1e6,
       .equation = "eq. (24)",
       .meaning = "torque limit of each motor (the plants clamp to it; saturation.mode torque "
                  "derives u_max from it)"}));
  v.push_back(row<P, &P::robot, &R::gravity>(
      {.path = "robot.gravity",
       .unit = "m/s^2",
       .lo = -1000,
       .hi = 1000,
       .equation = "eq. (4), (5b): eta_q",
       .meaning =
           "gravitational acceleration in the plane of motion; a vertical setup uses [0, -9.81]"}));
  v.push_back(row<P, &P::robot, &R::min_leg_sin>(
      {.path = "robot.min_leg_sin",
       .lo = 0,
       .hi = 0.9,
       .equation = "singularity margin",
       .meaning = "poses with |sin(crank_i, rod_i)| below this (leg stretched or folded, type 1) "
                  "are refused"}));
  v.push_back(row<P, &P::robot, &R::min_rod_sin>(
      {.path = "robot.min_rod_sin",
       .lo = 0,
       .hi = 0.9,
       .equation = "singularity margin",
       .meaning = "poses with |sin(rod_0, rod_1)| below this (rods aligned, type 2) are refused"}));
  // ---- controller (section III-A, eq. 9-12) ----
  v.push_back(row<P, &P::controller, &C::D>(
      {.path = "controller.D",
       .lo = 0.05,
       .hi = 10,
       .equation = "eq. (12)",
       .meaning = "damping of the cascade; V1, T_I, V2, T_R, T_L follow from D and T_el "
                  "(1/sqrt(2): V1 = 437.5 1/s, "
                  "T_I = 7 ms, V2 = 125 1/s, T_R = 4 ms, T_L = 7 ms)"}));
  v.push_back(row<P, &P::controller, &C::T_el>({.path = "controller.T_el",
                                                .unit = "s",
                                                .lo = 1e-5,
                                                .hi = 1,
                                                .equation = "eq. (10), (12), (14)",
                                                .meaning = "inverter delay the design assumes"}));
  v.push_back(row<P, &P::controller, &C::Ts>(
      {.path = "controller.Ts",
       .unit = "s",
       .lo = 1e-6,
       .hi = 0.01,
       .cross = {{"controller.T_el", false, "the inverter delay must be resolved by the sampling"}},
       .meaning = "controller sample time (4 kHz); the plant is integrated over Ts with the "
                  "command held"}));
  v.push_back(row<P, &P::controller, &C::discretization>(
      {.path = "controller.discretization",
       .equation = "eq. (11), (13c)",
       .meaning = "how K_pos, K_vel and K_A are discretized at Ts"}));
  v.push_back(row<P, &P::controller, &C::velocity_feedforward>(
      {.path = "controller.velocity_feedforward",
       .equation = "Fig. 3",
       .meaning = "xdot_ref into the velocity loop"}));
  v.push_back(row<P, &P::controller, &C::acceleration_feedforward>(
      {.path = "controller.acceleration_feedforward",
       .equation = "Fig. 3, eq. (10)",
       .meaning = "xddot_ref into u"}));
  // ---- anti_windup (sections III-B, IV, eq. 13-25) ----
  v.push_back(row<P, &P::anti_windup, &A::mode>(
      {.path = "anti_windup.mode",
       .equation = "eq. (13)-(25)",
       .meaning = "linear: no saturation (the reference run); saturated: the linear controller "
                  "with the saturation; "
                  "awcs: single-axis GLAWC, eq. (13)-(14); awca: multi-axis GLAWC, eq. (18)-(19), "
                  "(25); clamping: "
                  "conditional integration; backcalc: back-calculation with T_t; vector: "
                  "direction-preserving "
                  "scaling of u with back-calculation"}));
  v.push_back(
      row<P, &P::anti_windup, &A::T1>({.path = "anti_windup.T1",
                                       .unit = "s",
                                       .lo = 1e-5,
                                       .hi = 10,
                                       .equation = "eq. (14), (17)",
                                       .meaning = "P = (T2 s + 1)/(T1 s); ||H_delta||_1 = T1"}));
  v.push_back(row<P, &P::anti_windup, &A::T2>(
      {.path = "anti_windup.T2",
       .unit = "s",
       .lo = kMinTimeConstant,
       .cross = {{"anti_windup.T1", true, "eq. (14) needs 0 < T2 < T1"}},
       .equation = "eq. (14)",
       .meaning = "H_delta = T1/((T_el s + 1)(T2 s + 1)); L_v(inf) = 1 - T2/T1"}));
  v.push_back(row<P, &P::anti_windup, &A::gamma_rest>(
      {.path = "anti_windup.gamma_rest",
       .equation = "eq. (18), footnote",
       .meaning = "gamma while the reference rests: zero is the paper's, last keeps the last "
                  "direction of motion"}));
  v.push_back(row<P, &P::anti_windup, &A::k_select>(
      {.path = "anti_windup.k_select",
       .equation = "eq. (19), (25)",
       .meaning = "the scheduled axis k when both axes saturate: largest |u_i|/u_max,i (overload) "
                  "or largest "
                  "|xdot_i,ref| (dominant)"}));
  v.push_back(row<P, &P::anti_windup, &A::gamma_max>(
      {.path = "anti_windup.gamma_max",
       .lo = 1,
       .hi = 1e6,
       .equation = "eq. (18), (21)",
       .meaning = "|gamma(i,k)| is clipped to this where xdot_k,ref -> 0"}));
  v.push_back(row<P, &P::anti_windup, &A::T_t>(
      {.path = "anti_windup.T_t",
       .unit = "s",
       .lo = 1e-5,
       .hi = 10,
       .meaning = "tracking time constant of backcalc and vector"}));
  // ---- saturation (Fig. 4, eq. 24) ----
  v.push_back(row<P, &P::saturation, &S::u_max>(
      {.path = "saturation.u_max",
       .unit = "m/s^2",
       .lo = 1e-3,
       .hi = 1e6,
       .equation = "Fig. 4, eq. (15)",
       .meaning = "per-axis bound of sat_u_max in the linear framework (the paper's experiment: 25 "
                  "m/s^2)"}));
  v.push_back(row<P, &P::saturation, &S::mode>(
      {.path = "saturation.mode",
       .equation = "eq. (24)",
       .meaning = "static: u_max as given; torque: at each sample the largest box s u_max (u_max "
                  "gives its shape) "
                  "that keeps every torque of eq. (9) within robot.tau_max"}));
  // ---- scenario (section IV-B, V; Fig. 8-9) ----
  const auto custom = [](const P& p) { return p.scenario.builtin == ScenarioKind::Custom; };
  v.push_back(row<P, &P::scenario, &Sc::builtin>(
      {.path = "scenario.builtin",
       .equation = "section V, Fig. 8",
       .meaning = "a built-in scenario, or custom for start and segments"}));
  v.push_back(
      row<P, &P::scenario, &Sc::file>({.path = "scenario.file",
                                       .meaning = "a scenario file; when set it overrides builtin "
                                                  "(written only when set; relative to the working "
                                                  "directory)"},
                                      [](const P& p) { return !p.scenario.file.empty(); }));
  v.push_back(row<P, &P::scenario, &Sc::start>(
      {.path = "scenario.start",
       .unit = "m",
       .lo = -kMaxCoordinate,
       .hi = kMaxCoordinate,
       .meaning =
           "custom: the start point (the robot starts at rest there; written only for custom)"},
      custom));
  v.push_back(row<P, &P::scenario, &Sc::segments>(
      {.path = "scenario.segments",
       .extraBound = "at least one segment for custom without file",
       .meaning = "custom: the segments, in order (elements below; written only for custom)"},
      custom));
  v.push_back(row<P, &P::scenario, &Sc::speed_factor>(
      {.path = "scenario.speed_factor",
       .lo = 0.01,
       .hi = 100,
       .meaning = "multiplies every motion's peak acceleration (durations scale by "
                  "1/sqrt(speed_factor)); with a "
                  "file, multiplies the file's own factor"}));
  // ---- plant ----
  v.push_back(row<P, &P::plant, &Pl::type>(
      {.path = "plant.type",
       .equation = "eq. (10), (5a)",
       .meaning = "ideal: the linearized axes T_el x''' + x'' = u; model: the nonlinear robot of "
                  "eq. (5a) with the "
                  "inverter lag, RK4; bullet: a Bullet multibody of the same robot"}));
  v.push_back(row<P, &P::plant, &Pl::T_el>(
      {.path = "plant.T_el",
       .unit = "s",
       .lo = 1e-5,
       .hi = 1,
       .equation = "eq. (10)",
       .meaning = "the drives' real inverter delay (differs from controller.T_el "
                  "to model a mismatch)"}));
  v.push_back(
      row<P, &P::plant, &Pl::substeps>({.path = "plant.substeps",
                                        .lo = 1,
                                        .hi = 1000,
                                        .meaning = "integrator sub-steps per controller sample"}));
  const auto mm = [&v](auto r) { v.push_back(std::move(r)); };
  mm(row<P, &P::plant, &Pl::mismatch, &Mm::payload>({.path = "plant.mismatch.payload",
                                                     .unit = "kg",
                                                     .lo = 0,
                                                     .hi = 100,
                                                     .equation = "eq. (9): M^ != M",
                                                     .meaning = "extra mass at E"}));
  mm(row<P, &P::plant, &Pl::mismatch, &Mm::crank_mass_scale>(
      {.path = "plant.mismatch.crank_mass_scale",
       .lo = 0.01,
       .hi = 10,
       .equation = "eq. (9): M^ != M",
       .meaning = "factor on the crank point masses"}));
  mm(row<P, &P::plant, &Pl::mismatch, &Mm::rod_mass_scale>(
      {.path = "plant.mismatch.rod_mass_scale",
       .lo = 0.01,
       .hi = 10,
       .equation = "eq. (9): M^ != M",
       .meaning = "factor on the rod point masses"}));
  mm(row<P, &P::plant, &Pl::mismatch, &Mm::rotor_inertia_scale>(
      {.path = "plant.mismatch.rotor_inertia_scale",
       .lo = 0.01,
       .hi = 10,
       .equation = "eq. (9): M^ != M",
       .meaning = "factor on I_m"}));
  mm(row<P, &P::plant, &Pl::mismatch, &Mm::viscous_active>(
      {.path = "plant.mismatch.viscous_active",
       .unit = "N m s/rad",
       .lo = 0,
       .hi = 100,
       .meaning = "viscous friction at the motors (bullet only)"}));
  mm(row<P, &P::plant, &Pl::mismatch, &Mm::coulomb_active>(
      {.path = "plant.mismatch.coulomb_active",
       .unit = "N m",
       .lo = 0,
       .hi = 100,
       .meaning = "Coulomb friction at the motors (bullet only)"}));
  mm(row<P, &P::plant, &Pl::mismatch, &Mm::viscous_passive>(
      {.path = "plant.mismatch.viscous_passive",
       .unit = "N m s/rad",
       .lo = 0,
       .hi = 100,
       .meaning = "viscous friction at the elbows (bullet only)"}));
  mm(row<P, &P::plant, &Pl::mismatch, &Mm::coulomb_passive>(
      {.path = "plant.mismatch.coulomb_passive",
       .unit = "N m",
       .lo = 0,
       .hi = 100,
       .meaning = "Coulomb friction at the elbows (bullet only)"}));
  // ---- simulation (section V) ----
  v.push_back(row<P, &P::simulation, &Si::diverge_error>(
      {.path = "simulation.diverge_error",
       .unit = "m",
       .lo = 1e-4,
       .hi = 10,
       .meaning = "a position error |x - x_ref| beyond this stops the run as diverged at t (as do "
                  "a non-finite "
                  "state, leaving the workspace and reaching a singularity margin)"}));
  v.push_back(row<P, &P::simulation, &Si::settle_tolerance>(
      {.path = "simulation.settle_tolerance",
       .unit = "m",
       .lo = 1e-7,
       .hi = 0.1,
       .meaning = "the cycle time is the first sample from which E stays within this distance of "
                  "the final point"}));
  v.push_back(row<P, &P::simulation, &Si::t_end>(
      {.path = "simulation.t_end",
       .unit = "s",
       .lo = 0,
       .hi = 3600,
       .extraBound = "t_end / controller.Ts <= 2e+07 samples (with 0: the scenario's duration)",
       .meaning = "length of the run; 0: the scenario's own duration"}));
  // ---- governor (beyond the paper: docs/governor.md) ----
  using G = GovernorParams;
  // Written only when it differs from the defaults: a set without a governor keeps today's
  // text and hash.
  const auto governed = [](const P& p) { return !(p.governor == G{}); };
  v.push_back(row<P, &P::governor, &G::enabled>(
      {.path = "governor.enabled",
       .meaning = "time scaling of the reference's path parameter: the reference runs along the "
                  "same path at a path speed sdot in [sdot_min, 1], lowered where the loop would "
                  "saturate; false: the nominal timing"},
      governed));
  v.push_back(row<P, &P::governor, &G::method>(
      {.path = "governor.method",
       .equation = "eq. (24)",
       .meaning = "lookahead: the feasible path speed over the known path from the u_max box "
                  "minus the reserve (backward and forward pass, as time-optimal path "
                  "parametrization); online: lowered from the saturation depth and the position "
                  "error of the last sample"},
      governed));
  v.push_back(row<P, &P::governor, &G::reserve>(
      {.path = "governor.reserve",
       .lo = 0,
       .hi = 0.9,
       .equation = "eq. (24)",
       .meaning = "lookahead: share of u_max kept for the feedback, |x'' sdot^2 + x' sddot| <= (1 "
                  "- reserve) u_max on the motions whose nominal reference leaves the u_max box"},
      governed));
  v.push_back(row<P, &P::governor, &G::sddot_max>(
      {.path = "governor.sddot_max",
       .unit = "1/s",
       .lo = 0.1,
       .hi = 1e4,
       .meaning = "bound of |d sdot/dt|: the governed reference stays C1 (x_ref' sddot bounded)"},
      governed));
  v.push_back(row<P, &P::governor, &G::sdot_min>(
      {.path = "governor.sdot_min",
       .lo = 0.01,
       .hi = 1,
       .meaning = "the slowest path speed; a governed run lasts at most the scenario's duration "
                  "/ sdot_min"},
      governed));
  v.push_back(row<P, &P::governor, &G::gain_sat>(
      {.path = "governor.gain_sat",
       .lo = 0,
       .hi = 1e3,
       .meaning = "online: sdot lowered by this per unit of saturation depth max_i |u_i| / "
                  "u_max,i - 1 of the last sample"},
      governed));
  v.push_back(row<P, &P::governor, &G::gain_err>(
      {.path = "governor.gain_err",
       .unit = "1/m",
       .lo = 0,
       .hi = 1e6,
       .meaning = "online: sdot lowered by this per metre of |x_ref - x| beyond error_free"},
      governed));
  v.push_back(row<P, &P::governor, &G::error_free>(
      {.path = "governor.error_free",
       .unit = "m",
       .lo = 0,
       .hi = 0.1,
       .meaning = "online: the position error the governor tolerates before it slows the path"},
      governed));
  return v;
}

std::vector<Row<PointMass>> buildMassRows() {
  using M = PointMass;
  std::vector<Row<M>> v;
  v.push_back(
      row<M, &M::name>({.path = "robot.masses[].name", .meaning = "label (plots, exports)"}));
  v.push_back(row<M, &M::body>(
      {.path = "robot.masses[].body", .equation = "eq. (5b)", .meaning = "the link it rides on"}));
  v.push_back(row<M, &M::leg>({.path = "robot.masses[].leg",
                               .allowed = {0, 1},
                               .meaning = "the leg (ignored for end_effector)"}));
  v.push_back(row<M, &M::s>(
      {.path = "robot.masses[].s",
       .lo = 0,
       .hi = 1,
       .equation = "eq. (5b)",
       .meaning = "fraction along the link: crank A_i + s (B_i - A_i), rod B_i + s (E - B_i)"}));
  v.push_back(row<M, &M::m>({.path = "robot.masses[].m",
                             .unit = "kg",
                             .lo = 0,
                             .hi = 1000,
                             .equation = "eq. (5b)",
                             .meaning = "mass"}));
  return v;
}

std::vector<Row<SegmentSpec>> buildSegmentRows() {
  using G = SegmentSpec;
  const auto motion = [](const G& s) { return s.type != SegmentType::Rest; };
  std::vector<Row<G>> v;
  v.push_back(
      row<G, &G::type>({.path = "scenario.segments[].type", .meaning = "the kind of segment"}));
  v.push_back(row<G, &G::to>({.path = "scenario.segments[].to",
                              .unit = "m",
                              .lo = -kMaxCoordinate,
                              .hi = kMaxCoordinate,
                              .extraBound = "required for line; not the current point",
                              .meaning = "end point of a line"},
                             [](const G& s) { return s.type == SegmentType::Line; }));
  v.push_back(row<G, &G::center>(
      {.path = "scenario.segments[].center",
       .unit = "m",
       .lo = -kMaxCoordinate,
       .hi = kMaxCoordinate,
       .extraBound = "arc: away from the current point",
       .meaning = "centre of an arc; the arc starts at the current point, its radius is "
                  "the distance to it"},
      [](const G& s) { return s.type == SegmentType::Arc; }));
  v.push_back(
      row<G, &G::angle>({.path = "scenario.segments[].angle",
                         .unit = "rad",
                         .lo = -1000,
                         .hi = 1000,
                         .extraBound = "arc: nonzero",
                         .meaning = "signed swept angle of an arc, positive counter-clockwise"},
                        [](const G& s) { return s.type == SegmentType::Arc; }));
  v.push_back(row<G, &G::duration>(
      {.path = "scenario.segments[].duration",
       .unit = "s",
       .lo = 0,
       .hi = 3600,
       .nonzeroLo = kMinTimeConstant,
       .extraBound = "rest: > 0",
       .meaning = "a rest's length; a motion's duration if > 0 (then divided by "
                  "sqrt(speed_factor)), else taken from peak_accel"},
      [](const G& s) { return s.duration != 0; }));
  v.push_back(row<G, &G::peak_accel>(
      {.path = "scenario.segments[].peak_accel",
       .unit = "m/s^2",
       .lo = 0,
       .hi = 1e6,
       .nonzeroLo = 1e-6,
       .extraBound = "motion with duration 0: > 0",
       .meaning = "the peak |xddot_ref| component of the dominant axis over the "
                  "segment; sets the duration"},
      [](const G& s) { return s.type != SegmentType::Rest && s.peak_accel != 0; }));
  v.push_back(row<G, &G::profile>(
      {.path = "scenario.segments[].profile",
       .meaning = "motion profile s(tau), zero velocity and acceleration at both ends"},
      motion));
  return v;
}

}  // namespace

const std::vector<Row<ParamSet>>& paramRows() {
  static const std::vector<Row<ParamSet>> r = buildParamRows();
  return r;
}
const std::vector<Row<PointMass>>& massRows() {
  static const std::vector<Row<PointMass>> r = buildMassRows();
  return r;
}
const std::vector<Row<SegmentSpec>>& segmentRows() {
  static const std::vector<Row<SegmentSpec>> r = buildSegmentRows();
  return r;
}

std::string show(const json& v) {
  // Never dump a deep or large value whole: scalars are shown directly, containers by a
  // bounded walk of their first elements.
  std::string s;
  if (v.is_object())
    s = v.empty() ? "{}" : "{...} (an object of " + std::to_string(v.size()) + " members)";
  else if (v.is_array()) {
    s = "[";
    size_t n = 0;
    for (const json& e : v) {
      if (n++) s += ", ";
      s += e.is_structured() ? (e.is_array() ? "[...]" : "{...}") : e.dump();
      if (s.size() > 60) break;
    }
    s += "]";
  } else if (v.is_string()) {
    const std::string& t = v.get_ref<const std::string&>();
    s = json(t.size() > 80 ? t.substr(0, 80) : t)
            .dump(-1, ' ', false, json::error_handler_t::replace);
  } else
    s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

namespace {

int toInt(const json& v, const std::string& f) {
  const bool fits =
      v.is_number_unsigned()
          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())
          : v.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                v.get<std::int64_t>() <= std::numeric_limits<int>::max();
  if (!fits) throw ParamError(f, "an integer of 32 bits", show(v));
  return static_cast<int>(v.get<std::int64_t>());
}

json vec2(const json& v, const std::string& f) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw ParamError(f, "an array of 2 numbers", show(v));
  const double x = v[0].get<double>(), y = v[1].get<double>();
  if (!std::isfinite(x) || !std::isfinite(y)) throw ParamError(f, "finite numbers", show(v));
  return json::array({x, y});
}

/// The strict reader of one object through rows: each row's key read and type-checked in table
/// order, then any key no row knows is refused.
template <class T>
T objectFromJson(const json& j, const std::string& field, const std::vector<Row<T>>& rows,
                 const std::string& prefix, T out) {
  if (!j.is_object()) throw ParamError(field, "an object", show(j));
  std::vector<std::string> known;
  for (const Row<T>& r : rows) {
    const std::string key = r.path.substr(prefix.size());
    known.push_back(key);
    const auto it = j.find(key);
    if (it == j.end()) continue;
    const std::string f = field + "." + key;
    r.set(out, readJson(r, *it, f));
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw ParamError(field + "." + (it.key().empty() ? std::string("\"\"") : shortText(it.key())),
                       "a known field (" + list + ")", "unknown field " + show(json(it.key())));
    }
  return out;
}

/// Every member of a list element, as JSON (a line's `to` included, so that it reads back).
template <class T>
json allMembers(const T& e, const std::vector<Row<T>>& rows) {
  json j = json::object();
  for (const Row<T>& r : rows) j[r.path.substr(r.path.find("[].") + 3)] = r.get(e);
  return j;
}

}  // namespace

json readJson(const FieldSpec& f, const json& v, const std::string& field) {
  switch (f.type) {
    case FieldType::Number: {
      if (!v.is_number()) throw ParamError(field, "a number", show(v));
      const double d = v.get<double>();
      if (!std::isfinite(d)) throw ParamError(field, "a finite number", show(v));
      return d;
    }
    case FieldType::Integer:
      if (!v.is_number_integer()) throw ParamError(field, "an integer", show(v));
      return toInt(v, field);
    case FieldType::Flag:
      if (!v.is_boolean()) throw ParamError(field, "true or false", show(v));
      return v;
    case FieldType::String:
      if (!v.is_string()) throw ParamError(field, "a string", show(v));
      return v;
    case FieldType::Enum: {
      if (!v.is_string() ||
          std::find(f.names.begin(), f.names.end(), v.get<std::string>()) == f.names.end())
        throw ParamError(field, f.boundText(), show(v));
      return v;
    }
    case FieldType::Pair:
    case FieldType::Point:
      return vec2(v, field);
    case FieldType::IntPair:
      if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer())
        throw ParamError(field, "an array of 2 integers", show(v));
      return json::array({toInt(v[0], field + "[0]"), toInt(v[1], field + "[1]")});
    case FieldType::PointPair:
      if (!v.is_array() || v.size() != 2)
        throw ParamError(field, "two points [[x, y], [x, y]]", show(v));
      return json::array({vec2(v[0], field + "[0]"), vec2(v[1], field + "[1]")});
    case FieldType::List: {
      if (!v.is_array()) throw ParamError(field, "an array of objects", show(v));
      // Every member of each element, not only those the writer writes: a value the writer
      // omits (a duration <= 0) must reach validate(), not be dropped here.
      json out = json::array();
      const bool masses = f.path == "robot.masses";
      for (size_t i = 0; i < v.size(); ++i) {
        const std::string fi = field + "[" + std::to_string(i) + "]";
        out.push_back(masses ? allMembers(massFromJson(v[i], fi), massRows())
                             : allMembers(segmentFromJson(v[i], fi), segmentRows()));
      }
      return out;
    }
  }
  return v;
}

json massToJson(const PointMass& m) {
  json j = json::object();
  for (const Row<PointMass>& r : massRows())
    if (r.written(m)) j[r.path.substr(std::string("robot.masses[].").size())] = r.get(m);
  return j;
}

json segmentToJson(const SegmentSpec& s) {
  json j = json::object();
  for (const Row<SegmentSpec>& r : segmentRows())
    if (r.written(s)) j[r.path.substr(std::string("scenario.segments[].").size())] = r.get(s);
  return j;
}

PointMass massFromJson(const json& j, const std::string& field) {
  return objectFromJson<PointMass>(j, field, massRows(), "robot.masses[].", PointMass{});
}

SegmentSpec segmentFromJson(const json& j, const std::string& field) {
  SegmentSpec s =
      objectFromJson<SegmentSpec>(j, field, segmentRows(), "scenario.segments[].", SegmentSpec{});
  if (s.type == SegmentType::Line && !j.contains("to"))
    throw ParamError(field + ".to", "the end point [x, y] of the line", "nothing");
  return s;
}

}  // namespace schema_detail

using nlohmann::json;
using schema_detail::Row;
using schema_detail::show;

const std::vector<const FieldSpec*>& schemaFields() {
  static const std::vector<const FieldSpec*> all = [] {
    std::vector<const FieldSpec*> v;
    for (const auto& r : schema_detail::paramRows()) {
      v.push_back(&r);
      if (r.path == "robot.masses")
        for (const auto& m : schema_detail::massRows()) v.push_back(&m);
      if (r.path == "scenario.segments")
        for (const auto& s : schema_detail::segmentRows()) v.push_back(&s);
    }
    return v;
  }();
  return all;
}

namespace {

/// A dotted path split at its row: "robot.masses[2].m" -> row robot.masses, index 2, sub "m".
struct PathParts {
  const Row<ParamSet>* row = nullptr;
  std::vector<long> index;  ///< the [i] directly after the row's path
  std::string sub;          ///< the element field of a list ("m"), after [i].
};

/// Reads the indices "[0][1]" of `path` from `at` into `index`; returns where they end.
size_t readIndices(const std::string& path, size_t at, std::vector<long>& index) {
  size_t i = at;
  while (i < path.size() && path[i] == '[') {
    const size_t close = path.find(']', i);
    if (close == std::string::npos)
      throw ParamError(path, "a path like saturation.u_max[1]", "an unclosed [");
    const std::string num = path.substr(i + 1, close - i - 1);
    if (num.empty() || num.size() > 6 || num.find_first_not_of("0123456789") != std::string::npos)
      throw ParamError(path, "an index [0], [1], ...", "[" + num + "]");
    index.push_back(std::stol(num));
    i = close + 1;
  }
  return i;
}

PathParts splitPath(const std::string& path) {
  PathParts pp;
  for (const auto& r : schema_detail::paramRows()) {
    if (path.compare(0, r.path.size(), r.path) != 0) continue;
    if (path.size() != r.path.size() && path[r.path.size()] != '[') continue;
    pp.row = &r;
    const size_t i = readIndices(path, r.path.size(), pp.index);
    if (i < path.size()) {
      if (path[i] != '.' || r.type != FieldType::List || pp.index.size() != 1)
        throw ParamError(path, "a known parameter path", "\"" + path + "\"");
      pp.sub = path.substr(i + 1);
    }
    return pp;
  }
  throw ParamError(path, "a known parameter path (fivebar params --schema lists them)",
                   show(json(path)));
}

size_t checkIndex(const std::string& path, long i, size_t n) {
  if (i < 0 || static_cast<size_t>(i) >= n)
    throw ParamError(path, "an index below " + std::to_string(n), std::to_string(i));
  return static_cast<size_t>(i);
}

template <class T>
const Row<T>& elementRow(const std::vector<Row<T>>& rows, const std::string& prefix,
                         const std::string& sub, const std::string& path) {
  for (const Row<T>& r : rows)
    if (r.path == prefix + sub) return r;
  throw ParamError(path, "a known parameter path", show(json(path)));
}

/// The value v at the indices (an element of a pair, a point, two points), for `path`.
json atIndices(json v, const std::vector<long>& index, FieldType type, const std::string& path) {
  for (long i : index) {
    if (!v.is_array())
      throw ParamError(path, "no index on a " + std::string(typeName(type)),
                       "[" + std::to_string(i) + "]");
    v = json(v[checkIndex(path, i, v.size())]);
  }
  return v;
}

/// `whole` with the element at the indices replaced by `value`, which must be a number where a
/// number is (an integer where an integer is, finite): refused naming `path`
/// ("saturation.u_max[1]", "scenario.segments[0].to[0]").
json withElement(json whole, const std::vector<long>& index, const json& value,
                 const std::string& path) {
  json* at = &whole;
  for (long i : index) {
    if (!at->is_array()) throw ParamError(path, "no further index", "[" + std::to_string(i) + "]");
    at = &(*at)[checkIndex(path, i, at->size())];
  }
  if (!at->is_array()) {
    const bool integral = at->is_number_integer();
    if (!value.is_number() || (integral && !value.is_number_integer()))
      throw ParamError(path, integral ? "an integer" : "a number", schema_detail::show(value));
    if (value.is_number_float() && !std::isfinite(value.get<double>()))
      throw ParamError(path, "a finite number", schema_detail::show(value));
  }
  *at = value;
  return whole;
}

/// An element field with its indices: "to[0]" -> "to", {0}.
std::string subField(const std::string& sub, const std::string& path, std::vector<long>& index) {
  const size_t b = sub.find('[');
  if (b == std::string::npos) return sub;
  const size_t off = path.size() - sub.size();
  if (readIndices(path, off + b, index) != path.size())
    throw ParamError(path, "a known parameter path", schema_detail::show(json(path)));
  return sub.substr(0, b);
}

template <class T>
json getElement(const std::vector<T>& list, const std::vector<Row<T>>& rows,
                const std::string& prefix, const PathParts& pp, const std::string& path) {
  const size_t i = checkIndex(path, pp.index[0], list.size());
  if (pp.sub.empty()) {
    json j = json::object();
    for (const Row<T>& r : rows) j[r.path.substr(prefix.size())] = r.get(list[i]);
    return j;
  }
  std::vector<long> index;
  const Row<T>& r = elementRow(rows, prefix, subField(pp.sub, path, index), path);
  return atIndices(r.get(list[i]), index, r.type, path);
}

template <class T>
void setElement(std::vector<T>& list, const std::vector<Row<T>>& rows, const std::string& prefix,
                const PathParts& pp, const std::string& path, const json& value,
                T (*whole)(const json&, const std::string&)) {
  const size_t i = checkIndex(path, pp.index[0], list.size());
  if (pp.sub.empty()) {
    list[i] = whole(value, path);
    return;
  }
  std::vector<long> index;
  const Row<T>& r = elementRow(rows, prefix, subField(pp.sub, path, index), path);
  if (index.empty())
    r.set(list[i], schema_detail::readJson(r, value, path));
  else
    r.set(list[i],
          schema_detail::readJson(r, withElement(r.get(list[i]), index, value, path), path));
}

}  // namespace

const FieldSpec* findFieldSpec(const std::string& path) {
  try {
    const PathParts pp = splitPath(path);
    if (!pp.sub.empty()) {
      const std::string prefix = pp.row->path + "[].";
      const std::string sub = pp.sub.substr(0, pp.sub.find('['));
      for (const FieldSpec* f : schemaFields())
        if (f->path == prefix + sub) return f;
      return nullptr;
    }
    return pp.row;
  } catch (const ParamError&) {
    for (const FieldSpec* f : schemaFields())
      if (f->path == path) return f;
    return nullptr;
  }
}

std::string unitOf(const std::string& path) {
  const FieldSpec* f = findFieldSpec(path);
  return f ? f->unit : std::string();
}

json getValue(const ParamSet& p, const std::string& path) {
  const PathParts pp = splitPath(path);
  const Row<ParamSet>& r = *pp.row;
  if (r.type == FieldType::List) {
    if (pp.index.empty()) return r.get(p);
    if (r.path == "robot.masses")
      return getElement(p.robot.masses, schema_detail::massRows(), "robot.masses[].", pp, path);
    return getElement(p.scenario.segments, schema_detail::segmentRows(), "scenario.segments[].", pp,
                      path);
  }
  return atIndices(r.get(p), pp.index, r.type, path);
}

void setValue(ParamSet& p, const std::string& path, const json& value) {
  const PathParts pp = splitPath(path);
  const Row<ParamSet>& r = *pp.row;
  if (r.type == FieldType::List && !pp.index.empty()) {
    if (r.path == "robot.masses")
      setElement<PointMass>(p.robot.masses, schema_detail::massRows(), "robot.masses[].", pp, path,
                            value, &schema_detail::massFromJson);
    else
      setElement<SegmentSpec>(p.scenario.segments, schema_detail::segmentRows(),
                              "scenario.segments[].", pp, path, value,
                              &schema_detail::segmentFromJson);
    return;
  }
  if (pp.index.empty()) {
    r.set(p, schema_detail::readJson(r, value, path));
    return;
  }
  // An element of a pair, point or pair of points: change it in the whole value, then set that.
  r.set(p, schema_detail::readJson(r, withElement(r.get(p), pp.index, value, path), r.path));
}

double getNumber(const ParamSet& p, const std::string& path) {
  const json v = getValue(p, path);
  if (!v.is_number()) throw ParamError(path, "a numeric field", schema_detail::show(v));
  return v.get<double>();
}

void setNumber(ParamSet& p, const std::string& path, double value) {
  const FieldSpec* f = findFieldSpec(path);
  const bool integral = f && (f->type == FieldType::Integer || f->type == FieldType::IntPair);
  if (integral) {
    if (value != std::floor(value) || !(std::abs(value) < 2147483648.0))
      throw ParamError(path, "an integer", numberText(value));
    setValue(p, path, json(static_cast<int>(value)));
  } else {
    setValue(p, path, json(value));
  }
}

// ---- documentation ----------------------------------------------------------------------------

namespace {

std::string parentOf(const std::string& path) {
  const size_t dot = path.rfind('.');
  return dot == std::string::npos ? std::string() : path.substr(0, dot);
}

std::string mdEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|')
      o += "\\|";
    else
      o += c;
  }
  return o;
}

/// A default value as the docs show it: numbers in numberText's digits, arrays (also nested,
/// the two points of robot.A) as [a, b].
std::string valueText(const json& v) {
  if (v.is_number_float()) return numberText(v.get<double>());
  if (!v.is_array()) return v.dump();
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + valueText(v[i]);
  return s + "]";
}

std::string defaultText(const FieldSpec& f) {
  if (f.type == FieldType::List)
    return f.def.empty() ? "`[]`" : std::to_string(f.def.size()) + " elements (below)";
  if (f.type == FieldType::String && f.def.get<std::string>().empty()) return "`\"\"`";
  return "`" + valueText(f.def) + "`";
}

std::string boundsText(const FieldSpec& f) {
  std::string b;
  if (f.type == FieldType::Pair || f.type == FieldType::IntPair)
    b = "each " + f.boundText();
  else if (f.type == FieldType::Enum) {
    for (size_t i = 0; i < f.names.size(); ++i) b += (i ? ", " : "") + ("`" + f.names[i] + "`");
  } else if (f.type != FieldType::Flag && f.type != FieldType::String && f.type != FieldType::List)
    b = f.boundText();
  for (const CrossBound& c : f.cross)
    b += (b.empty() ? "" : "; ") + std::string(c.strict ? "< `" : "<= `") + c.other + "`";
  if (f.minItems > 0)
    b += (b.empty() ? "" : "; ") + std::string("at least ") + std::to_string(f.minItems);
  if (!f.extraBound.empty()) b += (b.empty() ? "" : "; ") + f.extraBound;
  return b.empty() ? "–" : b;
}

}  // namespace

const std::vector<std::string>& schemaSections() {
  static const std::vector<std::string> s = [] {
    std::vector<std::string> v;
    for (const FieldSpec* f : schemaFields()) {
      std::string parent = parentOf(f->path);
      if (std::find(v.begin(), v.end(), parent) == v.end()) v.push_back(parent);
    }
    return v;
  }();
  return s;
}

std::string schemaMarkdown(const std::string& section) {
  std::ostringstream o;
  o << "| Field | Type | Unit | Default | Bounds | Equation | Meaning |\n";
  o << "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const FieldSpec* f : schemaFields()) {
    if (parentOf(f->path) != section) continue;
    o << "| `" << f->path << "` | " << typeName(f->type) << " | "
      << (f->unit.empty() ? "–" : f->unit) << " | " << mdEscape(defaultText(*f)) << " | "
      << mdEscape(boundsText(*f)) << " | " << (f->equation.empty() ? "–" : mdEscape(f->equation))
      << " | " << mdEscape(f->meaning) << " |\n";
  }
  return o.str();
}

json schemaJson() {
  json out = json::array();
  for (const FieldSpec* f : schemaFields()) {
    json j{{"path", f->path},      {"type", typeName(f->type)}, {"unit", f->unit},
           {"default", f->def},    {"bound", boundsText(*f)},   {"equation", f->equation},
           {"meaning", f->meaning}};
    if (f->isNumeric() || f->type == FieldType::Integer) {
      if (std::isfinite(f->lo)) j["min"] = f->lo;
      if (std::isfinite(f->hi)) j["max"] = f->hi;
      j["min_open"] = f->loOpen;
      j["max_open"] = f->hiOpen;
    }
    if (!f->allowed.empty()) j["allowed"] = f->allowed;
    if (!f->names.empty()) j["names"] = f->names;
    for (const CrossBound& c : f->cross)
      j["cross"].push_back({{"other", c.other}, {"strict", c.strict}, {"why", c.why}});
    out.push_back(j);
  }
  return out;
}

}  // namespace fivebar
