#pragma once
// Files of parameter sets and scenarios: reading (strict, through core/params) and writing
// (atomic: a temporary file in the same directory, fsync, rename over the target).

#include <string>

#include "core/params/param_set.hpp"

namespace fivebar {

/// The whole text of a file, read through readBoundedTextFile (core/io/read_file.hpp: a
/// regular file of at most 16 MiB, else ParamError naming the path).
std::string readTextFile(const std::string& path);
/// A parameter file (bounded as readBoundedTextFile bounds it; parsed and validated as
/// paramsFromText does: nesting, duplicate keys, syntax errors with line and column).
ParamSet readParamsFile(const std::string& path);
/// Validates, then writes atomically.
void writeParamsFile(const std::string& path, const ParamSet& p);
/// Writes any text atomically: path.tmp-<pid>, fsync, rename over path.
void writeFileAtomic(const std::string& path, const std::string& text);

/// A scenario file (format: docs/parameters.md, "Scenario files").
ScenarioParams readScenarioFile(const std::string& path);
/// Inlines scenario.file into the set: the file's start and segments become a custom scenario,
/// its speed factor multiplies the set's (the run is the same, bit for bit). The algorithms
/// (Trajectory, Simulation) take scenarios already read; a set naming a file goes through this
/// first. Does nothing when scenario.file is empty.
void resolveScenarioFile(ParamSet& p);
ParamSet withScenarioInlined(ParamSet p);

}  // namespace fivebar
