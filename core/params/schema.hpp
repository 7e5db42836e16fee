#pragma once
// The parameter schema: one row per field of a parameter set, and nowhere else. A row holds the
// dotted path, the type, the unit, the default, the bounds (static, and the cross-field ones
// such as T2 < T1), the equation of the paper it belongs to, a one-line meaning, and how to read
// and write the field in a ParamSet. From the rows come:
//   - validation and its messages (param_validate.cpp): field, bound, value;
//   - JSON reading and writing (param_json.cpp, strict), the canonical form and its hash;
//   - get/set by dotted path ("anti_windup.T2", "saturation.u_max[1]", "robot.masses[3].m"),
//     used by sweeps and lessons;
//   - the units and names of the exports, the studio's parameter widgets (which add only label
//     markup, slider span and scale), and docs/parameters.md's field tables
//     (schemaMarkdown(), checked against the document by a test).
// A new parameter is one row here, plus the code that uses it.
//
// The elements of the two lists (robot.masses, scenario.segments) have rows of their own, with
// paths "robot.masses[].m" and "scenario.segments[].duration".

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params/param_set.hpp"

namespace fivebar {

enum class FieldType {
  Number,     ///< a finite double
  Integer,    ///< an int (32 bits)
  Flag,       ///< true / false
  Pair,       ///< two numbers, one per axis or motor: "saturation.u_max[1]"
  IntPair,    ///< two integers
  Point,      ///< a point or vector [x, y]
  PointPair,  ///< two points [[x, y], [x, y]]
  Enum,       ///< one of a list of names
  String,     ///< any text
  List,       ///< an array of objects with rows of their own (robot.masses, scenario.segments)
};
const char* typeName(FieldType t);

/// A cross-field bound: this field < (or <=) another numeric field.
struct CrossBound {
  std::string other{};  ///< dotted path of the other field ("anti_windup.T1")
  bool strict = true;   ///< < (true) or <= (false)
  std::string why{};    ///< the reason, quoted in the error ("eq. (14) needs 0 < T2 < T1")
};

/// The description of one field (the part that tools read: docs, studio, sweeps).
struct FieldSpec {
  std::string path{};  ///< "anti_windup.T2"; list elements: "robot.masses[].m"
  FieldType type = FieldType::Number;
  std::string unit{};  ///< SI ("s", "m/s^2", "N m"); empty: dimensionless or not a number
  /// Static bounds of a number, an integer, or each element of a pair, or each coordinate of a
  /// point (points without bounds: only finiteness is required, lo = -inf, hi = +inf).
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false, hiOpen = false;  ///< (lo, ...: lo excluded
  /// When > 0, a nonzero value must also have |v| >= nonzeroLo (0 means "not given": a
  /// segment's duration, peak_accel); said as "0, or in [nonzeroLo, hi]".
  double nonzeroLo = 0;
  std::vector<int> allowed{};        ///< integers: the allowed values ({+1, -1}); else bounds
  std::vector<std::string> names{};  ///< enums: the names, in the enum's order
  std::vector<CrossBound> cross{};   ///< cross-field bounds
  std::string extraBound{};          ///< a further bound in words, checked in code (docs only)
  std::size_t minItems = 0;          ///< lists: the fewest elements (when the list is in use)
  std::string equation{};            ///< "eq. (14)", "Fig. 4"; empty where the paper has none
  std::string meaning{};             ///< one line
  nlohmann::json def{};              ///< the default, as written in JSON (filled from ParamSet{})
  /// The bound as text, as ParamError says it ("in [0.05, 10]", "> 0 s", "+1 or -1").
  std::string boundText() const;
  /// True when v is within the static bounds.
  bool inBounds(double v) const;
  bool isNumeric() const { return type == FieldType::Number || type == FieldType::Pair; }
};

/// Every field of a parameter set, in document order: the top-level rows, each list followed by
/// its element rows.
const std::vector<const FieldSpec*>& schemaFields();
/// The row of a dotted path: exact ("controller.D"), or with indices ("saturation.u_max[1]" ->
/// the row of saturation.u_max, "robot.masses[2].m" -> "robot.masses[].m"); nullptr if none.
const FieldSpec* findFieldSpec(const std::string& path);
/// The unit of a path as findFieldSpec finds it ("" if none).
std::string unitOf(const std::string& path);

/// The value at a dotted path, as JSON: "controller.D" -> 0.707..., "saturation.u_max[1]" ->
/// 25.0, "robot.masses[2]" -> {...}, "anti_windup.mode" -> "awca". Throws ParamError for an
/// unknown path or an index out of range.
nlohmann::json getValue(const ParamSet& p, const std::string& path);
/// Sets the value at a dotted path, type-checked as the JSON reader checks it (throws
/// ParamError naming the path). Does not validate the set's bounds: call validate(p) after (a
/// sweep sets several paths, then validates once).
void setValue(ParamSet& p, const std::string& path, const nlohmann::json& value);
/// Numeric shorthands of getValue/setValue (Number fields and pair elements).
double getNumber(const ParamSet& p, const std::string& path);
void setNumber(ParamSet& p, const std::string& path, double value);

/// docs/parameters.md's field table of one section ("robot", "robot.masses[]", "controller",
/// ..., "plant.mismatch", "simulation"), as Markdown.
std::string schemaMarkdown(const std::string& section);
/// The sections schemaMarkdown knows, in document order.
const std::vector<std::string>& schemaSections();
/// The whole schema as JSON (`fivebar params --schema`).
nlohmann::json schemaJson();

/// The shortest text that reads back as v (std::to_chars), as error messages and the docs show
/// numbers.
std::string numberText(double v);

}  // namespace fivebar
