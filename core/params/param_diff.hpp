#pragma once
// The differences between two parameter sets as JSON values, field by field: what the studio
// shows before it uploads a set to a controller ("what the controller runs" against "what will
// run"), and what a user reads to see why two hashes differ.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fivebar {

struct JsonDifference {
  /// Dotted path of the field ("controller.D", "scenario.segments[2].to[0]"); empty for the
  /// whole value.
  std::string path;
  /// The value on each side; `discarded` (is_discarded()) where the field is absent.
  nlohmann::json before, after;
};

/// Every leaf where `before` and `after` differ, in the order of a depth-first walk with object
/// keys sorted. Objects are compared member by member, arrays of equal length element by
/// element; arrays of different length and values of different JSON types are one difference.
/// Numbers compare by value (1 and 1.0 are equal).
std::vector<JsonDifference> diffJson(const nlohmann::json& before, const nlohmann::json& after);

/// A JSON value for a user: compact text, "(absent)" for a discarded value.
std::string diffValueText(const nlohmann::json& value);

}  // namespace fivebar
