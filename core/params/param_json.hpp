#pragma once
// The parameter set's JSON format (version 1), read strictly through the schema
// (core/params/schema.cpp): every field type-checked and validated, unknown fields refused (a
// typo must not be ignored), errors name the field, the bound and the value. Missing fields keep
// their defaults. Files are io's (core/io/param_files.hpp). Field by field: docs/parameters.md.

#include <string>

#include <nlohmann/json.hpp>

#include "core/params/param_set.hpp"

namespace fivebar {

inline constexpr int kScenarioFormatVersion = 1;

nlohmann::json toJson(const ParamSet& p);
/// Parses and validates; throws ParamError.
ParamSet paramsFromJson(const nlohmann::json& j);
/// Reads (types, names, unknown fields: throws ParamError at the first) without checking the
/// bounds: validateAll (param_validate.hpp) then lists every bound violated.
ParamSet readParamsJson(const nlohmann::json& j);
/// Parses text (syntax errors name the source, the line and the column) and validates.
ParamSet paramsFromText(const std::string& text, const std::string& source = "parameters");
/// Parses JSON text; a syntax error or a number out of a double's range throws ParamError naming
/// `source`, the line and the column (and the field, for a number).
nlohmann::json parseJsonText(const std::string& text, const std::string& source);

/// A JSON value shortened for a message: at most 60 characters, and never a deep or large value
/// dumped whole (containers show their first elements; no recursion into nested ones).
std::string shortJson(const nlohmann::json& v);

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
