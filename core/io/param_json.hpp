#pragma once
// The parameter set's JSON format (version 1), read strictly: every field validated, unknown
// fields rejected (a typo must not be ignored), errors name the field, the bound and the value.
// Missing fields keep their defaults. Writing is atomic (temp file, then rename).
// Field by field: docs/parameters.md.

#include <string>

#include <nlohmann/json.hpp>

#include "core/io/param_set.hpp"

namespace fivebar {

nlohmann::json toJson(const ParamSet& p);
/// Parses and validates; throws ParamError.
ParamSet paramsFromJson(const nlohmann::json& j);
/// Parses text (syntax errors name the line and column) and validates.
ParamSet paramsFromText(const std::string& text, const std::string& source = "parameters");
ParamSet readParamsFile(const std::string& path);
/// Writes atomically: path.tmp-<pid>, fsync, rename over path.
void writeParamsFile(const std::string& path, const ParamSet& p);
/// Writes any text atomically.
void writeFileAtomic(const std::string& path, const std::string& text);
std::string readTextFile(const std::string& path);

/// Canonical text of a parameter set (sorted keys, fixed number format) and its SHA-256 hash
/// (hex) — what exports and the controller link call "the hash of the parameter set".
std::string canonicalText(const ParamSet& p);
std::string paramsHash(const ParamSet& p);

/// A scenario file: {"format": "fivebar-scenario", "version": 1, "start": [x, y],
/// "segments": [...], "speed_factor": 1}.
ScenarioParams readScenarioFile(const std::string& path);
nlohmann::json scenarioToJson(const ScenarioParams& s);

}  // namespace fivebar
