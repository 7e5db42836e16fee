#pragma once
// Shared by the reader fuzz targets (params_json_fuzz, yaml_import_fuzz, scenario_fuzz) and
// their corpus writer: the failure report and the seed parameter sets.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/params/param_json.hpp"
#include "core/params/presets.hpp"

namespace fivebar::fuzz {

/// A broken invariant: report it and abort (libFuzzer keeps the input as a crash).
[[noreturn]] inline void fail(const char* target, const std::string& what) {
  std::fprintf(stderr, "%s: %s\n", target, what.substr(0, 4000).c_str());
  std::abort();
}

/// Runs `read` on a fuzz input: true when it accepted the input; false when it refused it with
/// a ParamError that names a field and a bound in a bounded message. Anything else escaping
/// (another exception, a ParamError without field or bound, an unbounded message) aborts.
template <class Read>
bool acceptedOrRefused(const char* target, Read read) {
  try {
    read();
    return true;
  } catch (const ParamError& e) {
    if (e.field().empty() || e.bound().empty())
      fail(target, "empty field or bound: " + std::string(e.what()));
    if (std::string(e.what()).size() > 2000)
      fail(target, "unbounded message: " + std::string(e.what()));
    return false;
  } catch (const std::exception& e) {
    fail(target, std::string("escaped: ") + e.what());
  }
}

/// The defaults, every preset, and a custom scenario: the seeds' parameter sets.
inline std::vector<ParamSet> seedSets() {
  std::vector<ParamSet> v{ParamSet{}};
  for (const Preset& pr : presets()) v.push_back(applyPreset(ParamSet{}, pr.name));
  ParamSet c;
  c.scenario.builtin = ScenarioKind::Custom;
  c.scenario.start = Vec2(0.0, 0.3);
  SegmentSpec line;
  line.type = SegmentType::Line;
  line.to = Vec2(0.05, 0.3);
  line.peak_accel = 2.0;
  SegmentSpec arc;
  arc.type = SegmentType::Arc;
  arc.center = Vec2(0.0, 0.3);
  arc.angle = 1.5;
  arc.duration = 0.4;
  SegmentSpec rest;
  rest.type = SegmentType::Rest;
  rest.duration = 0.1;
  c.scenario.segments = {line, arc, rest};
  v.push_back(c);
  return v;
}

}  // namespace fivebar::fuzz
