#pragma once
// The options of a parameter set as enums, each with one name table: the names are what the
// JSON, the exports, the command line and the studio show; the code compares the enums.
//   name(AwMode::Awca) == "awca";   parseEnum<AwMode>("awca") == AwMode::Awca;
//   enumNames<AwMode>() == {"linear", "saturated", ...} (in the enum's order).

#include <cstddef>
#include <iterator>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/model/robot_params.hpp"

namespace fivebar {

/// Anti-windup strategies: the paper's Fig. 14 modes (linear, saturated, awcs eq. 13-14, awca
/// eq. 18-19 and 25) and the textbook alternatives (clamping, back-calculation, vector scaling).
enum class AwMode { Linear, Saturated, Awcs, Awca, Clamping, Backcalc, Vector };
/// Discretization of the controllers of eq. (11) and the anti-windup filters.
enum class Discretization { Tustin, BackwardEuler };
/// gamma of eq. (18) while the reference rests.
enum class GammaRest { Zero, Last };
/// The saturated axis k of eq. (19), (25) when both saturate.
enum class KSelect { Overload, Dominant };
/// u_max as given, or eq. (24) from the torque limits.
enum class SaturationMode { Static, Torque };
/// The built-in scenarios, or custom segments.
enum class ScenarioKind { Paper, Mild, Severe, Diagonal, Custom };
/// The plant: the linearized axes of eq. (10), the nonlinear robot of eq. (5a), Bullet.
enum class PlantType { Ideal, Model, Bullet };
/// A scenario segment.
enum class SegmentType { Line, Arc, Rest };
/// A segment's motion profile.
enum class ProfileKind { Quintic, Cycloidal };
/// The path-speed governor's method (docs/governor.md): online time scaling from the
/// saturation depth and the path error, or a look-ahead over the known path (the feasible path
/// speed from the u_max box minus a reserve, as time-optimal path parametrization computes it).
enum class GovernorMethod { Online, Lookahead };

/// The name table of each enum: EnumTable<E>::names[static_cast<int>(e)].
template <class E>
struct EnumTable;
#define FIVEBAR_ENUM_TABLE(E, ...)                             \
  template <>                                                  \
  struct EnumTable<E> {                                        \
    static constexpr std::string_view names[] = {__VA_ARGS__}; \
  }
FIVEBAR_ENUM_TABLE(AwMode, "linear", "saturated", "awcs", "awca", "clamping", "backcalc", "vector");
FIVEBAR_ENUM_TABLE(Discretization, "tustin", "backward_euler");
FIVEBAR_ENUM_TABLE(GammaRest, "zero", "last");
FIVEBAR_ENUM_TABLE(KSelect, "overload", "dominant");
FIVEBAR_ENUM_TABLE(SaturationMode, "static", "torque");
FIVEBAR_ENUM_TABLE(ScenarioKind, "paper", "mild", "severe", "diagonal", "custom");
FIVEBAR_ENUM_TABLE(PlantType, "ideal", "model", "bullet");
FIVEBAR_ENUM_TABLE(SegmentType, "line", "arc", "rest");
FIVEBAR_ENUM_TABLE(ProfileKind, "quintic", "cycloidal");
FIVEBAR_ENUM_TABLE(GovernorMethod, "online", "lookahead");
FIVEBAR_ENUM_TABLE(Body, "crank", "rod", "end_effector");
#undef FIVEBAR_ENUM_TABLE

/// The names of E in the enum's order.
template <class E>
const std::vector<std::string>& enumNames() {
  static const std::vector<std::string> v(std::begin(EnumTable<E>::names),
                                          std::end(EnumTable<E>::names));
  return v;
}
/// The name of a value ("awca").
template <class E>
const std::string& name(E e) {
  return enumNames<E>()[static_cast<std::size_t>(e)];
}
/// The value of a name, or nullopt.
template <class E>
std::optional<E> enumFromName(std::string_view s) {
  const auto& n = EnumTable<E>::names;
  for (std::size_t i = 0; i < std::size(n); ++i)
    if (n[i] == s) return static_cast<E>(i);
  return std::nullopt;
}
/// "linear, saturated, awcs, ..." (for messages).
template <class E>
std::string enumNameList(std::string_view sep = ", ") {
  std::string out;
  for (std::string_view n : EnumTable<E>::names) {
    if (!out.empty()) out += sep;
    out += n;
  }
  return out;
}
/// Every value of E in order.
template <class E>
std::vector<E> enumValues() {
  std::vector<E> v;
  for (std::size_t i = 0; i < std::size(EnumTable<E>::names); ++i) v.push_back(static_cast<E>(i));
  return v;
}

/// Streams the name ("awca"), as exports and reports write an option.
template <class E>
requires requires {
  EnumTable<E>::names;
}
std::ostream& operator<<(std::ostream& o, E e) {
  return o << name(e);
}

/// JSON holds an option by its name (nlohmann would write the enum's integer otherwise).
template <class E>
requires requires {
  EnumTable<E>::names;
}
void to_json(nlohmann::json& j, E e) {
  j = name(e);
}
template <class E>
requires requires {
  EnumTable<E>::names;
}
void from_json(const nlohmann::json& j, E& e);

/// The value of a name; throws ParamError(field, "one of <names>", "\"s\"") for another name.
template <class E>
E parseEnum(std::string_view s, const std::string& field) {
  if (const auto e = enumFromName<E>(s)) return *e;
  throw ParamError(field, "one of " + enumNameList<E>(), "\"" + std::string(s) + "\"");
}

template <class E>
requires requires {
  EnumTable<E>::names;
}
void from_json(const nlohmann::json& j, E& e) {
  if (!j.is_string()) throw ParamError("(option)", "one of " + enumNameList<E>(), j.dump());
  e = parseEnum<E>(j.get<std::string>(), "(option)");
}

}  // namespace fivebar
