// Validation of a parameter set through the schema: every numeric field and element against
// its static bounds, then its cross-field bounds, in the table's order; ParamError names the
// field (arrays indexed: "saturation.u_max[1]", "robot.masses[2].m"), the bound and the value.
#include <cmath>
#include <string>

#include "core/common/error.hpp"
#include "core/params/schema_rows.hpp"

namespace fivebar {
namespace {

using nlohmann::json;
using schema_detail::Row;

std::string indexed(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

/// A point's coordinates: finite, and within the row's bounds (named by index:
/// "scenario.start[1]").
void checkPoint(const FieldSpec& f, const json& v, const std::string& field) {
  for (size_t i = 0; i < 2; ++i) {
    const double c = v[i].get<double>();
    if (!std::isfinite(c)) throw ParamError(indexed(field, i), "finite", "non-finite");
    if (!f.inBounds(c)) throw ParamError(indexed(field, i), f.boundText(), numberText(c));
  }
}

/// The static bounds of one field's value (numbers, integers and the elements of pairs).
void checkStatic(const FieldSpec& f, const json& v, const std::string& field) {
  switch (f.type) {
    case FieldType::Number:
    case FieldType::Integer:
      if (!f.inBounds(v.get<double>()))
        throw ParamError(field, f.boundText(), numberText(v.get<double>()));
      break;
    case FieldType::Pair:
    case FieldType::IntPair:
      for (size_t i = 0; i < 2; ++i)
        if (!f.inBounds(v[i].get<double>()))
          throw ParamError(indexed(field, i), f.boundText(), numberText(v[i].get<double>()));
      break;
    case FieldType::Point:
      checkPoint(f, v, field);
      break;
    case FieldType::PointPair:
      for (size_t i = 0; i < 2; ++i) checkPoint(f, v[i], indexed(field, i));
      break;
    default:
      break;
  }
}

template <class T>
void checkElements(const std::vector<T>& list, const std::vector<Row<T>>& rows,
                   const std::string& path, const std::string& prefix) {
  for (size_t i = 0; i < list.size(); ++i)
    for (const Row<T>& r : rows)
      checkStatic(r, r.get(list[i]), indexed(path, i) + "." + r.path.substr(prefix.size()));
}

}  // namespace

void validate(const ParamSet& p) {
  for (const Row<ParamSet>& r : schema_detail::paramRows()) {
    checkStatic(r, r.get(p), r.path);
    for (const CrossBound& c : r.cross) {
      const double v = getNumber(p, r.path), other = getNumber(p, c.other);
      const FieldSpec* of = findFieldSpec(c.other);
      const std::string unit = of && !of->unit.empty() ? " " + of->unit : "";
      if (c.strict ? !(v < other) : !(v <= other))
        throw ParamError(
            r.path,
            std::string(c.strict ? "< " : "<= ") + c.other + " (" + numberText(other) + unit + ")",
            numberText(v), c.why);
    }
    if (r.path == "robot.masses") {
      if (p.robot.masses.size() < r.minItems)
        throw ParamError(r.path, "at least one point mass", "none");
      checkElements(p.robot.masses, schema_detail::massRows(), r.path, "robot.masses[].");
    }
    if (r.path == "scenario.segments") {
      if (p.scenario.builtin == ScenarioKind::Custom && p.scenario.file.empty() &&
          p.scenario.segments.empty())
        throw ParamError(r.path, "at least one segment for a custom scenario", "none");
      checkElements(p.scenario.segments, schema_detail::segmentRows(), r.path,
                    "scenario.segments[].");
    }
  }
}

RobotParams plantRobot(const ParamSet& p) {
  RobotParams r = p.robot;
  const MismatchParams& m = p.plant.mismatch;
  for (PointMass& pm : r.masses) {
    if (pm.body == Body::Crank) pm.m *= m.crank_mass_scale;
    if (pm.body == Body::Rod) pm.m *= m.rod_mass_scale;
  }
  if (m.payload > 0) r.masses.push_back({"payload", Body::EndEffector, 0, 1.0, m.payload});
  r.I_m *= m.rotor_inertia_scale;
  return r;
}

}  // namespace fivebar
