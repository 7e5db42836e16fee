#pragma once
// The parameter envelope of the controller: per-field bounds that an uploaded set must respect
// on top of the engine's own validation, and the allowed anti-windup modes and plants.
// File format (--envelope FILE), every member optional:
//   {"fields": {"anti_windup.T1": {"min": 1e-4, "max": 0.1}, "robot.tau_max": {"max": 20}},
//    "modes": ["awca", "awcs"], "plants": ["model"]}
// A field whose value is an array (saturation.u_max, robot.tau_max) is checked element-wise.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/link/params_messages.hpp"
#include "core/params/param_set.hpp"

namespace fivebar::controller {

struct FieldBound {
  std::optional<double> min, max;
};

struct Envelope {
  std::map<std::string, FieldBound> fields;
  std::vector<std::string> modes;
  std::vector<std::string> plants;

  /// The built-in envelope (docs/controller.md).
  static Envelope builtin();
  /// Reads a file; throws fivebar::Error naming the problem.
  static Envelope fromFile(const std::string& path);
  /// Every violation of the set (empty: inside).
  std::vector<link::ParamViolation> check(const ParamSet& p) const;
};

}  // namespace fivebar::controller
