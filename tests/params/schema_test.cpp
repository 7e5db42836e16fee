// The parameter schema (core/params/schema.cpp), tested from its own table: every test below
// iterates schemaFields(), so a new row is covered without a new test. What the table promises
// (units, bounds, names, defaults) is checked against what validate(), getValue/setValue and the
// JSON reader do, and docs/parameters.md's field tables against schemaMarkdown().
//
// The only hand-kept lists are the three below: the dimensionless fields, the numeric fields
// that have no static bound by design, and the adjustments that keep a bound under test the
// only one in play where bounds interact (Ts <= T_el, T2 < T1).

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/params/param_json.hpp"
#include "core/params/param_set.hpp"
#include "core/params/schema.hpp"

namespace fivebar {
namespace {

using nlohmann::json;

// ---- the hand-kept lists ------------------------------------------------------------------

/// Number, Pair and Point fields that are dimensionless. Any other such field without a unit
/// fails DimensionalFieldsHaveAUnit.
const std::set<std::string> kDimensionless = {
    "robot.min_leg_sin",
    "robot.min_rod_sin",
    "robot.masses[].s",
    "controller.D",
    "anti_windup.gamma_max",
    "scenario.speed_factor",
    "plant.mismatch.crank_mass_scale",
    "plant.mismatch.rod_mass_scale",
    "plant.mismatch.rotor_inertia_scale",
    "governor.reserve",   // a share of u_max
    "governor.sdot_min",  // a path-speed ratio
    "governor.gain_sat",  // per unit of saturation depth (a ratio)
};

/// Number, Integer and Pair fields without any finite static bound, by design, and why.
const std::map<std::string, std::string> kUnbounded = {};

/// Adjustments made before a field is tested (bounds, set/get, JSON), keyed by the field's
/// schema path: they move the fields its bounds interact with out of the way, so that only the
/// bound under test is violated, or make the field one that is written.
struct Adjustment {
  std::string path;
  json value;
};
const std::map<std::string, std::vector<Adjustment>> kPrepare = {
    // Ts up to its bound 0.01 would also break Ts <= T_el.
    {"controller.Ts", {{"controller.T_el", 1.0}}},
    // T_el down to its bound 1e-5 would also break Ts <= T_el.
    {"controller.T_el", {{"controller.Ts", 1e-6}}},
    // T1 down to its bound 1e-5 would also break T2 < T1 (T2 at its own bound 1e-6).
    {"anti_windup.T1", {{"anti_windup.T2", 1e-6}}},
    // T2 inside its bounds (lo + 1 = 1 s) needs T2 < T1.
    {"anti_windup.T2", {{"anti_windup.T1", 10.0}}},
    // A segment's center and angle are written (and read back) only for an arc.
    {"scenario.segments[].center", {{"scenario.segments[0].type", "arc"}}},
    {"scenario.segments[].angle", {{"scenario.segments[0].type", "arc"}}},
};

// ---- helpers ------------------------------------------------------------------------------

bool isIntegral(const FieldSpec& f) {
  return f.type == FieldType::Integer || f.type == FieldType::IntPair;
}
bool hasStaticBounds(const FieldSpec& f) {
  return f.type == FieldType::Number || f.type == FieldType::Integer || f.type == FieldType::Pair ||
         f.type == FieldType::IntPair;
}

/// The schema path with every list index filled in: "robot.masses[].m" -> "robot.masses[0].m".
std::string concrete(std::string path) {
  for (size_t i; (i = path.find("[]")) != std::string::npos;) path.replace(i, 2, "[0]");
  return path;
}

/// The base set of the tests: the defaults (seven point masses) with a custom scenario of one
/// line, so that both lists have an element 0.
ParamSet baseSet() {
  ParamSet p;
  p.scenario.builtin = ScenarioKind::Custom;
  SegmentSpec s;
  s.type = SegmentType::Line;
  s.to = Vec2(-0.10, 0.25);
  s.peak_accel = 10.0;
  p.scenario.segments = {s};
  return p;
}

/// The base set with the field's adjustments (kPrepare) applied.
ParamSet prepared(const FieldSpec& f) {
  ParamSet p = baseSet();
  if (const auto it = kPrepare.find(f.path); it != kPrepare.end())
    for (const Adjustment& a : it->second) setValue(p, a.path, a.value);
  return p;
}

/// A value inside the field's static bounds and different from `current`: an allowed value,
/// the midpoint, lo + 1 or hi - 1 for half-open ranges, current + 0.125 without bounds.
double insideValue(const FieldSpec& f, double current) {
  if (!f.allowed.empty()) {
    for (int a : f.allowed)
      if (a != current) return a;
    return f.allowed.front();
  }
  const bool loF = std::isfinite(f.lo), hiF = std::isfinite(f.hi);
  double v = current + 0.125;
  if (loF && hiF) {
    v = f.lo + (f.hi - f.lo) / 2;
    if (v == current) v = f.lo + (f.hi - f.lo) / 4;  // symmetric bounds around the default
  } else if (loF)
    v = f.lo + 1;
  else if (hiF)
    v = f.hi - 1;
  return isIntegral(f) ? std::floor(v) : v;
}

/// One step past (or before) a bound, large enough to be representable there.
double stepAt(const FieldSpec& f, double bound) {
  return isIntegral(f) ? 1.0 : std::max(std::abs(bound) * 1e-9, 1e-12);
}

std::string testName(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

const FieldSpec* fieldOf(const std::string& path) {
  for (const FieldSpec* f : schemaFields())
    if (f->path == path) return f;
  return nullptr;
}

/// The JSON pointer of a concrete path: "robot.A[0][1]" -> /robot/A/0/1.
json::json_pointer pointerOf(const std::string& path) {
  std::string s = "/";
  for (char ch : path) {
    if (ch == '.' || ch == '[')
      s += '/';
    else if (ch != ']')
      s += ch;
  }
  return json::json_pointer(s);
}

// ---- generated cases ----------------------------------------------------------------------

/// A numeric leaf of a field: a number or integer, an element of a pair, point or two points.
struct NumericCase {
  const FieldSpec* f;
  std::string path;  ///< concrete: "saturation.u_max[1]", "robot.masses[0].m", "robot.A[1][0]"
};
void PrintTo(const NumericCase& c, std::ostream* o) {
  *o << c.path;
}

std::vector<NumericCase> numericCases() {
  std::vector<NumericCase> v;
  for (const FieldSpec* f : schemaFields()) {
    const std::string p = concrete(f->path);
    switch (f->type) {
      case FieldType::Number:
      case FieldType::Integer:
        v.push_back({f, p});
        break;
      case FieldType::Pair:
      case FieldType::IntPair:
      case FieldType::Point:
        for (int i = 0; i < 2; ++i) v.push_back({f, p + "[" + std::to_string(i) + "]"});
        break;
      case FieldType::PointPair:
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j)
            v.push_back({f, p + "[" + std::to_string(i) + "][" + std::to_string(j) + "]"});
        break;
      default:
        break;
    }
  }
  return v;
}

/// One finite static bound of a Number, Integer or Pair field (each element of a pair).
struct BoundCase {
  const FieldSpec* f;
  std::string path;
  bool upper;
};
void PrintTo(const BoundCase& c, std::ostream* o) {
  *o << c.path << (c.upper ? " hi" : " lo");
}

std::vector<BoundCase> boundCases() {
  std::vector<BoundCase> v;
  for (const NumericCase& n : numericCases()) {
    if (!hasStaticBounds(*n.f)) continue;
    if (std::isfinite(n.f->lo)) v.push_back({n.f, n.path, false});
    if (std::isfinite(n.f->hi)) v.push_back({n.f, n.path, true});
  }
  return v;
}

std::vector<NumericCase> allowedCases() {
  std::vector<NumericCase> v;
  for (const NumericCase& n : numericCases())
    if (isIntegral(*n.f) && !n.f->allowed.empty()) v.push_back(n);
  return v;
}

struct CrossCase {
  const FieldSpec* f;
  std::string path;
  CrossBound c;
};
void PrintTo(const CrossCase& c, std::ostream* o) {
  *o << c.path << (c.c.strict ? " < " : " <= ") << c.c.other;
}

std::vector<CrossCase> crossCases() {
  std::vector<CrossCase> v;
  for (const FieldSpec* f : schemaFields())
    for (const CrossBound& c : f->cross) v.push_back({f, concrete(f->path), c});
  return v;
}

std::vector<NumericCase> enumCases() {
  std::vector<NumericCase> v;
  for (const FieldSpec* f : schemaFields())
    if (f->type == FieldType::Enum) v.push_back({f, concrete(f->path)});
  return v;
}

/// Every field, by its concrete path (for the path errors).
std::vector<NumericCase> fieldCases() {
  std::vector<NumericCase> v;
  for (const FieldSpec* f : schemaFields()) v.push_back({f, concrete(f->path)});
  return v;
}

/// The fields that take an index: pairs, points, two points, lists.
std::vector<NumericCase> indexedCases() {
  std::vector<NumericCase> v;
  for (const NumericCase& c : fieldCases())
    if (c.f->type == FieldType::Pair || c.f->type == FieldType::IntPair ||
        c.f->type == FieldType::Point || c.f->type == FieldType::PointPair ||
        c.f->type == FieldType::List)
      v.push_back(c);
  return v;
}

// ---- the table itself ---------------------------------------------------------------------

TEST(SchemaTable, EveryPathIsUniqueAndFindsItsRow) {
  std::set<std::string> seen;
  for (const FieldSpec* f : schemaFields()) {
    EXPECT_TRUE(seen.insert(f->path).second) << "duplicate row " << f->path;
    EXPECT_EQ(findFieldSpec(f->path), f) << f->path;
    EXPECT_EQ(findFieldSpec(concrete(f->path)), f) << concrete(f->path);
  }
  EXPECT_GT(seen.size(), 40u);
}

TEST(SchemaTable, EveryFieldHasAMeaning) {
  for (const FieldSpec* f : schemaFields()) EXPECT_FALSE(f->meaning.empty()) << f->path;
}

TEST(SchemaTable, DimensionalFieldsHaveAUnit) {
  int checked = 0;
  for (const FieldSpec* f : schemaFields()) {
    const bool numeric = f->type == FieldType::Number || f->type == FieldType::Pair ||
                         f->type == FieldType::Point || f->type == FieldType::PointPair;
    if (!numeric) {
      EXPECT_EQ(kDimensionless.count(f->path), 0u) << f->path << " is not a number";
      continue;
    }
    ++checked;
    if (kDimensionless.count(f->path)) {
      EXPECT_TRUE(f->unit.empty())
          << f->path << " is listed as dimensionless but has unit " << f->unit;
    } else {
      EXPECT_FALSE(f->unit.empty())
          << f->path << " has no unit: give it one, or add it to kDimensionless";
    }
  }
  for (const std::string& p : kDimensionless)
    EXPECT_NE(fieldOf(p), nullptr) << "kDimensionless names " << p << ", which is no field";
  EXPECT_GT(checked, 30);
}

TEST(SchemaTable, NumericFieldsHaveAFiniteBound) {
  for (const FieldSpec* f : schemaFields()) {
    if (!hasStaticBounds(*f)) continue;
    const bool bounded = std::isfinite(f->lo) || std::isfinite(f->hi) || !f->allowed.empty();
    if (kUnbounded.count(f->path)) {
      EXPECT_FALSE(bounded) << f->path << " has bounds now: remove it from kUnbounded";
    } else {
      EXPECT_TRUE(bounded) << f->path << " (" << typeName(f->type)
                           << ") has no finite bound: give it lo or hi, or allowed values";
    }
    EXPECT_FALSE(f->loOpen && std::isinf(f->lo)) << f->path;
    EXPECT_FALSE(f->hiOpen && std::isinf(f->hi)) << f->path;
    if (std::isfinite(f->lo) && std::isfinite(f->hi)) {
      EXPECT_LT(f->lo, f->hi) << f->path;
    }
  }
  for (const auto& [p, why] : kUnbounded)
    EXPECT_NE(fieldOf(p), nullptr) << "kUnbounded names " << p << ", which is no field";
}

TEST(SchemaTable, EnumsHaveNames) {
  for (const FieldSpec* f : schemaFields()) {
    if (f->type != FieldType::Enum) {
      EXPECT_TRUE(f->names.empty()) << f->path;
      continue;
    }
    ASSERT_FALSE(f->names.empty()) << f->path;
    const std::set<std::string> unique(f->names.begin(), f->names.end());
    EXPECT_EQ(unique.size(), f->names.size()) << f->path << " repeats a name";
    for (const std::string& n : f->names) EXPECT_FALSE(n.empty()) << f->path;
    EXPECT_EQ(f->boundText().rfind("one of ", 0), 0u) << f->path;
  }
}

TEST(SchemaTable, CrossBoundsNameNumericFields) {
  for (const CrossCase& c : crossCases()) {
    const FieldSpec* o = findFieldSpec(c.c.other);
    ASSERT_NE(o, nullptr) << c.path << " refers to " << c.c.other;
    EXPECT_EQ(o->type, FieldType::Number) << c.c.other;
    EXPECT_EQ(c.f->type, FieldType::Number) << c.path;
    EXPECT_EQ(o->unit, c.f->unit) << c.path << " and " << c.c.other << " are compared";
    EXPECT_FALSE(c.c.why.empty()) << c.path;
  }
}

TEST(SchemaDefaults, DefaultsValidate) {
  EXPECT_NO_THROW(validate(ParamSet{}));
  EXPECT_NO_THROW(validate(baseSet()));
  const ParamSet back = paramsFromText(toJson(ParamSet{}).dump(2), "defaults");
  EXPECT_EQ(paramsHash(back), paramsHash(ParamSet{}));
}

TEST(SchemaDefaults, EachDefaultLiesWithinItsBounds) {
  const ParamSet d;
  for (const FieldSpec* f : schemaFields()) {
    SCOPED_TRACE(f->path);
    const json& v = f->def;
    ASSERT_FALSE(v.is_null()) << "no default";
    if (f->path.find("[]") == std::string::npos) {
      EXPECT_EQ(getValue(d, f->path), v);
    }
    switch (f->type) {
      case FieldType::Number:
      case FieldType::Integer:
        ASSERT_TRUE(v.is_number());
        EXPECT_TRUE(f->inBounds(v.get<double>())) << v << " not " << f->boundText();
        break;
      case FieldType::Pair:
      case FieldType::IntPair:
        ASSERT_TRUE(v.is_array() && v.size() == 2);
        for (const json& e : v)
          EXPECT_TRUE(f->inBounds(e.get<double>())) << e << " not " << f->boundText();
        break;
      case FieldType::Point:
        ASSERT_TRUE(v.is_array() && v.size() == 2);
        for (const json& e : v) EXPECT_TRUE(std::isfinite(e.get<double>()));
        break;
      case FieldType::PointPair:
        ASSERT_TRUE(v.is_array() && v.size() == 2);
        for (const json& pt : v)
          for (const json& e : pt) EXPECT_TRUE(std::isfinite(e.get<double>()));
        break;
      case FieldType::Enum:
        ASSERT_TRUE(v.is_string());
        EXPECT_NE(std::find(f->names.begin(), f->names.end(), v.get<std::string>()),
                  f->names.end());
        break;
      case FieldType::Flag:
        EXPECT_TRUE(v.is_boolean());
        break;
      case FieldType::String:
        EXPECT_TRUE(v.is_string());
        break;
      case FieldType::List:
        ASSERT_TRUE(v.is_array());
        EXPECT_GE(v.size(), f->minItems);
        break;
    }
    // Cross bounds hold between the defaults.
    for (const CrossBound& c : f->cross) {
      const double a = v.get<double>(), b = getNumber(d, c.other);
      EXPECT_TRUE(c.strict ? a < b : a <= b) << c.other;
    }
  }
}

// ---- set by path, JSON round trip, wrong types ---------------------------------------------

class SchemaNumeric : public testing::TestWithParam<NumericCase> {};

TEST_P(SchemaNumeric, SetThenGetReturnsTheValue) {
  const NumericCase& c = GetParam();
  const ParamSet before = prepared(*c.f);
  ASSERT_NO_THROW(validate(before));
  ParamSet p = before;
  const double old = getNumber(p, c.path);
  const double v = insideValue(*c.f, old);
  ASSERT_NE(v, old) << "the generated value must differ from the current one";
  if (hasStaticBounds(*c.f)) {
    ASSERT_TRUE(c.f->inBounds(v)) << v << " " << c.f->boundText();
  }
  setNumber(p, c.path, v);
  EXPECT_EQ(getNumber(p, c.path), v);
  EXPECT_EQ(getValue(p, c.path).get<double>(), v);
  EXPECT_NO_THROW(validate(p)) << "a value inside the bounds must give a valid set";
  // Exactly that leaf changed.
  const json diff = json::diff(toJson(before), toJson(p));
  EXPECT_EQ(diff.size(), 1u) << diff.dump();
  // setValue with a JSON number does the same.
  ParamSet q = before;
  setValue(q, c.path, isIntegral(*c.f) ? json(static_cast<int>(v)) : json(v));
  EXPECT_EQ(paramsHash(q), paramsHash(p));
}

TEST_P(SchemaNumeric, JsonRoundTripKeepsTheValueAndTheHash) {
  const NumericCase& c = GetParam();
  const ParamSet before = prepared(*c.f);
  ParamSet p = before;
  const double v = insideValue(*c.f, getNumber(p, c.path));
  setNumber(p, c.path, v);
  const std::string text = toJson(p).dump(2);
  const ParamSet back = paramsFromText(text, "round trip");
  EXPECT_EQ(getNumber(back, c.path), v) << text;
  EXPECT_EQ(paramsHash(back), paramsHash(p));
  EXPECT_NE(paramsHash(p), paramsHash(before)) << "the change must show in the JSON";
  EXPECT_EQ(toJson(back), toJson(p));
}

TEST_P(SchemaNumeric, WrongTypeIsRefusedNamingThePath) {
  const NumericCase& c = GetParam();
  ParamSet p = prepared(*c.f);
  const double old = getNumber(p, c.path);
  for (const json& bad : {json("0.5"), json(nullptr), json(true), json::array({1.0})}) {
    try {
      setValue(p, c.path, bad);
      ADD_FAILURE() << c.path << " took " << bad;
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), c.path) << bad;
    }
    EXPECT_EQ(getNumber(p, c.path), old) << "a refused value must leave the set unchanged";
  }
  if (!isIntegral(*c.f)) {
    for (double bad :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      try {
        setNumber(p, c.path, bad);
        ADD_FAILURE() << c.path << " took " << bad;
      } catch (const ParamError& e) {
        EXPECT_EQ(e.field(), c.path) << bad;
      }
      EXPECT_EQ(getNumber(p, c.path), old);
    }
  }
  if (isIntegral(*c.f)) {
    try {
      setNumber(p, c.path, 0.5);
      ADD_FAILURE() << c.path << " took 0.5";
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), c.path);
      EXPECT_EQ(e.bound(), "an integer");
    }
    try {
      setValue(p, c.path, json(1.0));
      ADD_FAILURE() << c.path << " took 1.0";
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), c.path);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Fields, SchemaNumeric, testing::ValuesIn(numericCases()),
                         [](const auto& i) { return testName(i.param.path); });

// ---- static bounds -------------------------------------------------------------------------

class SchemaBound : public testing::TestWithParam<BoundCase> {};

TEST_P(SchemaBound, OneStepPastIsRefusedNamingTheField) {
  const BoundCase& c = GetParam();
  const FieldSpec& f = *c.f;
  const double b = c.upper ? f.hi : f.lo;
  const bool open = c.upper ? f.hiOpen : f.loOpen;
  const double s = stepAt(f, b);
  const double edge = open ? (c.upper ? b - s : b + s) : b;
  const double past = open ? b : (c.upper ? b + s : b - s);
  ASSERT_TRUE(f.inBounds(edge)) << edge;
  ASSERT_FALSE(f.inBounds(past)) << past;
  ASSERT_NE(edge, past);

  ParamSet p = prepared(f);
  setNumber(p, c.path, edge);
  EXPECT_NO_THROW(validate(p)) << c.path << " = " << numberText(edge)
                               << " is within its bounds; if another bound breaks, add the "
                                  "adjustment to kPrepare";
  setNumber(p, c.path, past);
  ASSERT_EQ(getNumber(p, c.path), past);
  try {
    validate(p);
    ADD_FAILURE() << c.path << " = " << numberText(past) << " passed, bound " << f.boundText();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), c.path);
    EXPECT_EQ(e.bound(), f.boundText());
    EXPECT_EQ(e.value(), numberText(past));
  }
  // The JSON reader refuses it the same way (the value put into the JSON of the valid set: a
  // set's own JSON need not write an invalid value, e.g. a duration <= 0).
  setNumber(p, c.path, edge);
  json j = toJson(p);
  j[pointerOf(c.path)] = isIntegral(f) ? json(static_cast<int>(past)) : json(past);
  try {
    paramsFromJson(j);
    ADD_FAILURE() << "paramsFromJson took " << c.path << " = " << numberText(past);
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), c.path);
    EXPECT_EQ(e.bound(), f.boundText());
  }
}

INSTANTIATE_TEST_SUITE_P(Fields, SchemaBound, testing::ValuesIn(boundCases()), [](const auto& i) {
  return testName(i.param.path) + (i.param.upper ? "_hi" : "_lo");
});

class SchemaAllowed : public testing::TestWithParam<NumericCase> {};

TEST_P(SchemaAllowed, OnlyTheAllowedValuesPass) {
  const NumericCase& c = GetParam();
  const std::vector<int>& allowed = c.f->allowed;
  for (int a : allowed) {
    ParamSet p = prepared(*c.f);
    setNumber(p, c.path, a);
    EXPECT_NO_THROW(validate(p)) << a;
  }
  const auto [mn, mx] = std::minmax_element(allowed.begin(), allowed.end());
  std::vector<int> refused{*mn - 1, *mx + 1};
  for (int i = *mn + 1; i < *mx; ++i)
    if (std::find(allowed.begin(), allowed.end(), i) == allowed.end()) refused.push_back(i);
  for (int r : refused) {
    ParamSet p = prepared(*c.f);
    setNumber(p, c.path, r);
    try {
      validate(p);
      ADD_FAILURE() << c.path << " = " << r << " passed, allowed " << c.f->boundText();
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), c.path);
      EXPECT_EQ(e.bound(), c.f->boundText());
      EXPECT_EQ(e.value(), numberText(r));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Fields, SchemaAllowed, testing::ValuesIn(allowedCases()),
                         [](const auto& i) { return testName(i.param.path); });

// ---- cross-field bounds --------------------------------------------------------------------

class SchemaCross : public testing::TestWithParam<CrossCase> {};

TEST_P(SchemaCross, BreakingItIsRefusedNamingTheField) {
  const CrossCase& c = GetParam();
  ParamSet p = prepared(*c.f);
  const double v = insideValue(*c.f, getNumber(p, c.path));
  const FieldSpec* of = findFieldSpec(c.c.other);
  ASSERT_NE(of, nullptr);
  // Holding: other just above (strict) or equal (non-strict); broken: equal (strict) or just
  // below (non-strict).
  const double s = stepAt(*of, v);
  const double holds = c.c.strict ? v + s : v, breaks = c.c.strict ? v : v - s;
  ASSERT_TRUE(of->inBounds(holds) && of->inBounds(breaks)) << c.c.other;
  setNumber(p, c.path, v);
  setNumber(p, c.c.other, holds);
  EXPECT_NO_THROW(validate(p)) << c.path << " = " << numberText(v) << ", " << c.c.other << " = "
                               << numberText(holds);
  setNumber(p, c.c.other, breaks);
  try {
    validate(p);
    ADD_FAILURE() << c.path << " = " << numberText(v) << ", " << c.c.other << " = "
                  << numberText(breaks) << " passed";
  } catch (const ParamError& e) {
    const std::string op = c.c.strict ? "< " : "<= ";
    EXPECT_EQ(e.field(), c.path);
    EXPECT_EQ(e.bound().rfind(op + c.c.other, 0), 0u) << e.bound();
    EXPECT_NE(e.bound().find(numberText(breaks)), std::string::npos) << e.bound();
    EXPECT_EQ(e.value(), numberText(v));
    EXPECT_NE(std::string(e.what()).find(c.c.why), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Fields, SchemaCross, testing::ValuesIn(crossCases()), [](const auto& i) {
  return testName(i.param.path) + "_" + testName(i.param.c.other);
});

// ---- enums ---------------------------------------------------------------------------------

class SchemaEnum : public testing::TestWithParam<NumericCase> {};

TEST_P(SchemaEnum, EveryNameIsAcceptedAndAnUnknownOneRefused) {
  const NumericCase& c = GetParam();
  for (const std::string& n : c.f->names) {
    ParamSet p = prepared(*c.f);
    setValue(p, c.path, n);
    EXPECT_EQ(getValue(p, c.path), json(n));
    const ParamSet back = paramsFromText(toJson(p).dump(), "enum");
    EXPECT_EQ(getValue(back, c.path), json(n));
  }
  ParamSet p = prepared(*c.f);
  const json old = getValue(p, c.path);
  for (const json& bad : {json("no_such_name"), json(""), json(1)}) {
    try {
      setValue(p, c.path, bad);
      ADD_FAILURE() << c.path << " took " << bad;
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), c.path);
      EXPECT_EQ(e.bound(), c.f->boundText());
      EXPECT_EQ(e.bound().rfind("one of ", 0), 0u) << e.bound();
    }
    EXPECT_EQ(getValue(p, c.path), old);
  }
  // The JSON reader refuses an unknown name too.
  json j = toJson(p);
  j[pointerOf(c.path)] = "no_such_name";
  try {
    paramsFromJson(j);
    ADD_FAILURE() << "paramsFromJson took " << c.path << " = no_such_name";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), c.path);
    EXPECT_EQ(e.bound(), c.f->boundText());
  }
}

INSTANTIATE_TEST_SUITE_P(Fields, SchemaEnum, testing::ValuesIn(enumCases()),
                         [](const auto& i) { return testName(i.param.path); });

// ---- path errors ---------------------------------------------------------------------------

class SchemaPath : public testing::TestWithParam<NumericCase> {};

void expectPathError(const std::function<void()>& call, const std::string& path,
                     const std::string& bound = {}) {
  try {
    call();
    ADD_FAILURE() << path << " was accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), path);
    if (!bound.empty()) {
      EXPECT_EQ(e.bound(), bound) << path;
    }
  }
}

TEST_P(SchemaPath, UnknownPathIsRefusedNamingIt) {
  const NumericCase& c = GetParam();
  ParamSet p = baseSet();
  for (const std::string& bad : {c.path + "x", c.path + ".x"}) {
    EXPECT_EQ(findFieldSpec(bad), nullptr) << bad;
    expectPathError([&] { getValue(p, bad); }, bad);
    expectPathError([&] { setValue(p, bad, json(1.0)); }, bad);
  }
  EXPECT_EQ(paramsHash(p), paramsHash(baseSet()));
}

class SchemaIndex : public testing::TestWithParam<NumericCase> {};

TEST_P(SchemaIndex, IndexOutOfRangeIsRefused) {
  const NumericCase& c = GetParam();
  ParamSet p = baseSet();
  std::vector<std::pair<std::string, size_t>> bad;  // path, size
  switch (c.f->type) {
    case FieldType::Pair:
    case FieldType::IntPair:
    case FieldType::Point:
      bad = {{c.path + "[2]", 2}};
      break;
    case FieldType::PointPair:
      bad = {{c.path + "[2]", 2}, {c.path + "[0][2]", 2}};
      break;
    case FieldType::List: {
      const size_t n = getValue(p, c.path).size();
      const std::string sub = c.path == "robot.masses" ? ".m" : ".duration";
      bad = {{c.path + "[" + std::to_string(n) + "]", n},
             {c.path + "[" + std::to_string(n) + "]" + sub, n}};
      break;
    }
    default:
      FAIL() << "not an indexed field";
  }
  for (const auto& [path, n] : bad) {
    const std::string bound = "an index below " + std::to_string(n);
    expectPathError([&] { getValue(p, path); }, path, bound);
    expectPathError([&] { setValue(p, path, json(1.0)); }, path, bound);
  }
}

TEST_P(SchemaPath, WrongTypeOfTheWholeFieldIsRefused) {
  const NumericCase& c = GetParam();
  ParamSet p = baseSet();
  const json bad = c.f->type == FieldType::String ? json(1.0) : json("x");
  expectPathError([&] { setValue(p, c.path, bad); }, c.path);
  EXPECT_EQ(paramsHash(p), paramsHash(baseSet()));
}

INSTANTIATE_TEST_SUITE_P(Fields, SchemaPath, testing::ValuesIn(fieldCases()),
                         [](const auto& i) { return testName(i.param.path); });
INSTANTIATE_TEST_SUITE_P(Fields, SchemaIndex, testing::ValuesIn(indexedCases()),
                         [](const auto& i) { return testName(i.param.path); });

TEST(SchemaPathErrors, FixedExamples) {
  ParamSet p = baseSet();
  expectPathError([&] { getValue(p, "controller.Tss"); }, "controller.Tss");
  expectPathError([&] { getValue(p, "nonsense"); }, "nonsense");
  expectPathError([&] { getValue(p, "controller"); }, "controller");
  expectPathError([&] { setValue(p, "robot.masses[0].mass", 1.0); }, "robot.masses[0].mass");
  expectPathError([&] { getNumber(p, "saturation.u_max[2]"); }, "saturation.u_max[2]",
                  "an index below 2");
  expectPathError([&] { setNumber(p, "robot.masses[7].m", 1.0); }, "robot.masses[7].m",
                  "an index below 7");
  expectPathError([&] { setValue(p, "controller.D", "0.7"); }, "controller.D", "a number");
  expectPathError([&] { setValue(p, "saturation.u_max[1]", "25"); }, "saturation.u_max[1]");
}

// ---- docs/parameters.md --------------------------------------------------------------------

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SchemaDocs, ParametersMdHoldsTheGeneratedTables) {
  const std::string doc = slurp(FIVEBAR_SOURCE_DIR "/docs/parameters.md");
  ASSERT_FALSE(doc.empty()) << "cannot read docs/parameters.md";
  const std::string close = "<!-- /schema -->";
  // Markers are lines of their own (the prose may quote one).
  size_t markers = 0;
  for (size_t pos = 0; (pos = doc.find("\n<!-- schema:", pos)) != std::string::npos; ++pos)
    ++markers;
  EXPECT_EQ(markers, schemaSections().size())
      << "docs/parameters.md has a <!-- schema:... --> marker per section of the schema, no more";
  for (const std::string& sec : schemaSections()) {
    const std::string open = "\n<!-- schema:" + sec + " -->\n";
    const std::string expected = schemaMarkdown(sec);
    const std::string paste = open.substr(1) + expected + close;
    const size_t at = doc.find(open);
    if (at == std::string::npos) {
      ADD_FAILURE() << "docs/parameters.md has no table for section `" << sec
                    << "`; regenerate with: build/release/app/cli/fivebar params "
                       "--schema-markdown, and paste:\n"
                    << paste;
      continue;
    }
    EXPECT_EQ(doc.find(open, at + 1), std::string::npos) << "section `" << sec << "` twice";
    const size_t begin = at + open.size(), end = doc.find(close, begin);
    ASSERT_NE(end, std::string::npos) << "section `" << sec << "`: no " << close;
    EXPECT_EQ(doc.substr(begin, end - begin), expected)
        << "docs/parameters.md's table of section `" << sec
        << "` differs from the schema; regenerate with: build/release/app/cli/fivebar params "
           "--schema-markdown, and paste:\n"
        << paste;
  }
}

// ---- coverage of the generated cases ------------------------------------------------------

TEST(SchemaCases, EveryNumericFieldIsGenerated) {
  // Every Number/Integer/Pair/IntPair/Point/PointPair field yields numeric cases, every bounded
  // one bound or allowed cases, every enum an enum case: nothing is skipped.
  std::set<std::string> numeric, bounded, enums;
  for (const NumericCase& c : numericCases()) numeric.insert(c.f->path);
  for (const BoundCase& c : boundCases()) bounded.insert(c.f->path);
  for (const NumericCase& c : allowedCases()) bounded.insert(c.f->path);
  for (const NumericCase& c : enumCases()) enums.insert(c.f->path);
  for (const FieldSpec* f : schemaFields()) {
    const bool isNum = f->type == FieldType::Number || f->type == FieldType::Integer ||
                       f->type == FieldType::Pair || f->type == FieldType::IntPair ||
                       f->type == FieldType::Point || f->type == FieldType::PointPair;
    EXPECT_EQ(numeric.count(f->path), isNum ? 1u : 0u) << f->path;
    if (hasStaticBounds(*f) && !kUnbounded.count(f->path)) {
      EXPECT_EQ(bounded.count(f->path), 1u) << f->path;
    }
    EXPECT_EQ(enums.count(f->path), f->type == FieldType::Enum ? 1u : 0u) << f->path;
  }
  for (const auto& [path, adj] : kPrepare)
    EXPECT_NE(fieldOf(path), nullptr) << "kPrepare names " << path << ", which is no field";
}

}  // namespace
}  // namespace fivebar
