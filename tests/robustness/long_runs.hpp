#pragma once
// Generated inputs of the bounded-work class (issue #13): a scenario file of many short
// segments, and parameter sets of long runs. Shared by tests/robustness/bounded_work_test.cpp
// and the benchmark bench/bounded/bench_bounded.cpp, so that both measure the same thing.

#include <cstdio>
#include <string>

namespace fivebar::robustness {

/// A scenario file of `segments` segments, 2 ms each (8 samples at 4 kHz), cycling line, arc,
/// arc back, line back, rest about the default start (0.10, 0.25) m: moves of 10 um, so that
/// the run neither diverges nor leaves the workspace, and its length is 2 ms per segment.
inline std::string manySegmentScenario(long segments) {
  std::string s = R"({"format": "fivebar-scenario", "start": [0.1, 0.25], "segments": [)";
  const char* cycle[5] = {
      R"({"type": "line", "to": [0.10001, 0.25], "duration": 0.002})",
      R"({"type": "arc", "center": [0.10001, 0.25001], "angle": 0.5, "duration": 0.002})",
      R"({"type": "arc", "center": [0.10001, 0.25001], "angle": -0.5, "duration": 0.002})",
      R"({"type": "line", "to": [0.1, 0.25], "duration": 0.002})",
      R"({"type": "rest", "duration": 0.002})"};
  s.reserve(static_cast<std::size_t>(segments) * 80 + 100);
  for (long i = 0; i < segments; ++i) {
    if (i > 0) s += ",\n";
    s += cycle[i % 5];
  }
  s += "]}\n";
  return s;
}

/// A parameter set (JSON) of the default robot and controller running the paper scenario for
/// t_end seconds at sample time Ts.
inline std::string longRunParams(double t_end, double Ts = 0.00025) {
  char b[200];
  std::snprintf(b, sizeof b,
                R"({"format": "fivebar-params", "controller": {"Ts": %.17g},)"
                R"( "simulation": {"t_end": %.17g}})",
                Ts, t_end);
  return b;
}

}  // namespace fivebar::robustness
