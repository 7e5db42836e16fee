// Validation of a parameter set through the schema: every numeric field and element against
// its static bounds, then its cross-field bounds, in the table's order; ParamError names the
// field (arrays indexed: "saturation.u_max[1]", "robot.masses[2].m"), the bound and the value.
#include <cmath>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/params/param_validate.hpp"
#include "core/params/schema_rows.hpp"

namespace fivebar {
namespace {

using nlohmann::json;
using schema_detail::Row;

std::string indexed(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

/// Where violations go: validate() throws the first one (as it always did), validateAll()
/// collects up to a limit and goes on.
class Violations {
 public:
  explicit Violations(std::vector<ParamError>* collect = nullptr, std::size_t limit = 0)
      : collect_(collect), limit_(limit) {}
  void add(ParamError e) {
    if (!collect_) throw e;
    if (collect_->size() < limit_) collect_->push_back(std::move(e));
  }
  bool full() const { return collect_ && collect_->size() >= limit_; }

 private:
  std::vector<ParamError>* collect_;
  std::size_t limit_;
};

/// A point's coordinates: finite, and within the row's bounds (named by index:
/// "scenario.start[1]").
void checkPoint(const FieldSpec& f, const json& v, const std::string& field, Violations& out) {
  for (size_t i = 0; i < 2; ++i) {
    const double c = v[i].get<double>();
    if (!std::isfinite(c))
      out.add(ParamError(indexed(field, i), "finite", "non-finite"));
    else if (!f.inBounds(c))
      out.add(ParamError(indexed(field, i), f.boundText(), numberText(c)));
  }
}

/// The static bounds of one field's value (numbers, integers and the elements of pairs).
void checkStatic(const FieldSpec& f, const json& v, const std::string& field, Violations& out) {
  switch (f.type) {
    case FieldType::Number:
    case FieldType::Integer:
      if (!f.inBounds(v.get<double>()))
        out.add(ParamError(field, f.boundText(), numberText(v.get<double>())));
      break;
    case FieldType::Pair:
    case FieldType::IntPair:
      for (size_t i = 0; i < 2; ++i)
        if (!f.inBounds(v[i].get<double>()))
          out.add(ParamError(indexed(field, i), f.boundText(), numberText(v[i].get<double>())));
      break;
    case FieldType::Point:
      checkPoint(f, v, field, out);
      break;
    case FieldType::PointPair:
      for (size_t i = 0; i < 2; ++i) checkPoint(f, v[i], indexed(field, i), out);
      break;
    default:
      break;
  }
}

template <class T>
void checkElements(const std::vector<T>& list, const std::vector<Row<T>>& rows,
                   const std::string& path, const std::string& prefix, Violations& out) {
  for (size_t i = 0; i < list.size() && !out.full(); ++i)
    for (const Row<T>& r : rows)
      checkStatic(r, r.get(list[i]), indexed(path, i) + "." + r.path.substr(prefix.size()), out);
}

void validateInto(const ParamSet& p, Violations& out) {
  for (const Row<ParamSet>& r : schema_detail::paramRows()) {
    if (out.full()) return;
    // The lists are checked element by element below (not as one JSON value of every element).
    if (r.type != FieldType::List) checkStatic(r, r.get(p), r.path, out);
    for (const CrossBound& c : r.cross) {
      const double v = getNumber(p, r.path), other = getNumber(p, c.other);
      const FieldSpec* of = findFieldSpec(c.other);
      const std::string unit = of && !of->unit.empty() ? " " + of->unit : "";
      if (c.strict ? !(v < other) : !(v <= other))
        out.add(ParamError(
            r.path,
            std::string(c.strict ? "< " : "<= ") + c.other + " (" + numberText(other) + unit + ")",
            numberText(v), c.why));
    }
    if (r.path == "robot.masses") {
      if (p.robot.masses.size() < r.minItems)
        out.add(ParamError(r.path, "at least one point mass", "none"));
      checkElements(p.robot.masses, schema_detail::massRows(), r.path, "robot.masses[].", out);
    }
    if (r.path == "scenario.segments") {
      if (p.scenario.builtin == ScenarioKind::Custom && p.scenario.file.empty() &&
          p.scenario.segments.empty())
        out.add(ParamError(r.path, "at least one segment for a custom scenario", "none"));
      checkElements(p.scenario.segments, schema_detail::segmentRows(), r.path,
                    "scenario.segments[].", out);
    }
  }
}

}  // namespace

void validate(const ParamSet& p) {
  Violations throwFirst;
  validateInto(p, throwFirst);
}

std::vector<ParamError> validateAll(const ParamSet& p, std::size_t limit) {
  std::vector<ParamError> all;
  Violations collect(&all, limit);
  validateInto(p, collect);
  return all;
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
