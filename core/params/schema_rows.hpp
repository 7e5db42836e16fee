#pragma once
// The schema's rows with their accessors (internal to core/params: schema.cpp, param_json.cpp,
// param_validate.cpp). A Row<T> is a FieldSpec plus how to read and write the field in a T (the
// ParamSet for top-level rows, a PointMass or a SegmentSpec for list elements) as JSON.

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params/schema.hpp"

namespace fivebar::schema_detail {

template <class T>
struct Row : FieldSpec {
  std::function<nlohmann::json(const T&)> get;
  /// Stores a value already converted by readJson (type-checked).
  std::function<void(T&, const nlohmann::json&)> set;
  /// Whether toJson writes the field (optional fields: scenario.file only when set, ...).
  std::function<bool(const T&)> written;
};

const std::vector<Row<ParamSet>>& paramRows();
const std::vector<Row<PointMass>>& massRows();
const std::vector<Row<SegmentSpec>>& segmentRows();

/// Converts a JSON value to the row's type, throwing ParamError(field, "a number", ...) as the
/// strict reader says it; returns the value normalized (a Pair as [a, b] of doubles, an enum as
/// its name, a List as an array of complete elements). Lists are read element by element
/// through their rows (unknown keys refused).
nlohmann::json readJson(const FieldSpec& f, const nlohmann::json& v, const std::string& field);

/// Elements of the lists, to and from JSON through their rows.
nlohmann::json massToJson(const PointMass& m);
nlohmann::json segmentToJson(const SegmentSpec& s);
PointMass massFromJson(const nlohmann::json& j, const std::string& field);
SegmentSpec segmentFromJson(const nlohmann::json& j, const std::string& field);

/// A JSON value shortened for a message (at most 60 characters; never the whole of a large
/// value; no recursion into deep values).
std::string show(const nlohmann::json& v);

}  // namespace fivebar::schema_detail
