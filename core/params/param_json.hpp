#pragma once
// The parameter set's JSON format (version 1), read strictly through the schema
// (core/params/schema.cpp): every field type-checked and validated, unknown fields refused (a
// typo must not be ignored), errors name the field, the bound and the value. Missing fields keep
// their defaults. Files are io's (core/io/param_files.hpp). Field by field: docs/parameters.md.

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/params/param_set.hpp"

namespace fivebar {

inline constexpr int kScenarioFormatVersion = 1;

nlohmann::json toJson(const ParamSet& p);
/// Parses and validates; throws ParamError.
ParamSet paramsFromJson(const nlohmann::json& j);
/// Reads (types, names, unknown fields: throws ParamError at the first) without checking the
/// bounds: validateAll (param_validate.hpp) then lists every bound violated.
ParamSet readParamsJson(const nlohmann::json& j);
/// Parses text as parseJsonText does and validates; every ParamError names `source` (in its
/// field or its detail: "anti_windup.T2: expected ..., got 5e-324 (in p.json)").
ParamSet paramsFromText(const std::string& text, const std::string& source = "parameters");

/// Deepest nesting of arrays and objects the readers accept (as the link protocol's).
inline constexpr std::size_t kMaxParamJsonDepth = 64;

/// Parses JSON text strictly, with no recursion on the input's depth (nlohmann's iterative SAX
/// parser builds the tree on an explicit stack). Throws ParamError naming `source`, the line and
/// the column, for: a syntax error; nesting deeper than kMaxParamJsonDepth (the field where it
/// starts named); a key twice in one object ({"D": -5, "D": 0.7}: the key path named); a number
/// beyond the range of a double (the field named). Values in messages are bounded (keys at
/// most 80 characters). Texts come bounded by core/io/read_file.hpp.
nlohmann::json parseJsonText(const std::string& text, const std::string& source);

/// Rethrows e with "in SOURCE" added to its detail, unless the field or the detail already
/// names source.
[[noreturn]] void rethrowInSource(const ParamError& e, const std::string& source);

/// A JSON value shortened for a message: at most 60 characters, and never a deep or large value
/// dumped whole (containers show their first elements; no recursion into nested ones).
std::string shortJson(const nlohmann::json& v);
/// A text (a key, a file's word) shortened for a message: at most `max` bytes, then "...".
std::string shortText(const std::string& s, std::size_t max = 80);

/// Canonical text of a parameter set (docs/link-protocol.md 8.5: sorted keys, shortest round-trip
/// numbers; the same bytes as link::canonicalJson of its JSON) and its SHA-256 hash
/// (hex) — what exports and the controller link call "the hash of the parameter set".
std::string canonicalText(const ParamSet& p);
std::string paramsHash(const ParamSet& p);

/// A scenario document: {"format": "fivebar-scenario", "version": 1, "name": ..., "description":
/// ..., "start": [x, y], "segments": [...], "speed_factor": 1}, as a custom ScenarioParams.
/// Errors name `source` and the field ("arc.json: segments[1].angle").
ScenarioParams scenarioFromJson(const nlohmann::json& j, const std::string& source);
nlohmann::json scenarioToJson(const ScenarioParams& s);

}  // namespace fivebar
