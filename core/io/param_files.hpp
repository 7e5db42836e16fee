#pragma once
// Files of parameter sets and scenarios: reading (strict, through core/params) and writing
// (atomic, through core/io/atomic_file.hpp).

#include <string>

#include "core/io/atomic_file.hpp"
#include "core/params/param_set.hpp"

namespace fivebar {

/// The whole text of a file, read through readBoundedTextFile (core/io/read_file.hpp: a
/// regular file of at most 16 MiB, else ParamError naming the path).
std::string readTextFile(const std::string& path);
/// A parameter file (bounded as readBoundedTextFile bounds it; parsed and validated as
/// paramsFromText does: nesting, duplicate keys, syntax errors with line and column).
ParamSet readParamsFile(const std::string& path);
/// Validates, then writes atomically (writeFileAtomic; inputsToProtect as there).
void writeParamsFile(const std::string& path, const ParamSet& p,
                     const std::vector<std::string>& inputsToProtect = {});
/// Validates, then writes the set into an open file and commits it (for a target opened, and
/// so checked, before the set was made).
void writeParamsFile(AtomicFile& out, const ParamSet& p);

/// A scenario file (format: docs/parameters.md, "Scenario files").
ScenarioParams readScenarioFile(const std::string& path);
/// Inlines scenario.file into the set: the file's start and segments become a custom scenario,
/// its speed factor multiplies the set's (the run is the same, bit for bit). The algorithms
/// (Trajectory, Simulation) take scenarios already read; a set naming a file goes through this
/// first. Does nothing when scenario.file is empty.
void resolveScenarioFile(ParamSet& p);
ParamSet withScenarioInlined(ParamSet p);

}  // namespace fivebar
