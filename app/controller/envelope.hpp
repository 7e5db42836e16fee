#pragma once
// The parameter envelope of the controller: what an uploaded set must respect on top of the
// engine's own validation (docs/controller.md, "Parameter envelope"). Two parts:
//  - fixed rules against the controller's own set (the one it started with, whose Ts is the
//    loop's and whose plant is the robot behind it): the robot's geometry, masses and gravity,
//    controller.Ts and plant.type must equal the controller's own; the torque limits and the
//    divergence bound may not exceed it and the singularity margins may not go below it; a
//    set naming scenario.file is refused (the controller never opens a path a client names).
//    No envelope file can lift these.
//  - configurable ranges (--envelope FILE, every member optional):
//      {"fields": {"anti_windup.T1": {"min": 1e-4, "max": 0.1}, "robot.tau_max": {"max": 20}},
//       "modes": ["awca", "awcs"], "plants": ["model"]}
//    A field whose value is an array (saturation.u_max, robot.tau_max) is checked element-wise.
// Every function here is pure (no I/O, no clock): the upload worker calls them.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/link/params_messages.hpp"
#include "core/params/param_set.hpp"

namespace fivebar::controller {

struct FieldBound {
  std::optional<double> min, max;
};

/// The configurable part of the envelope.
struct EnvelopeConfig {
  std::map<std::string, FieldBound> fields;
  std::vector<std::string> modes;
  std::vector<std::string> plants;

  /// The built-in ranges (docs/controller.md).
  static EnvelopeConfig builtin();
  /// Reads a file; throws fivebar::Error naming the problem.
  static EnvelopeConfig fromFile(const std::string& path);
};
using Envelope = EnvelopeConfig;

/// A fixed rule against the controller's own set.
struct OwnRule {
  enum class Kind { kEqual, kAtMost, kAtLeast };
  std::string path;  ///< dotted path in the parameter set's JSON ("robot.masses")
  Kind kind = Kind::kEqual;
  std::string why;  ///< quoted in the bound ("the robot's geometry")
};
/// The fixed rules, in the order they are checked (docs/controller.md's table).
const std::vector<OwnRule>& ownRules();

/// Every envelope violation of `uploaded` (at most `limit`): scenario.file, the fixed rules
/// against `controllerOwn`, then the configured ranges, modes and plants. Empty: inside.
std::vector<link::ParamViolation> checkEnvelope(const ParamSet& uploaded,
                                                const ParamSet& controllerOwn,
                                                const EnvelopeConfig& config,
                                                std::size_t limit = link::kMaxViolations);

/// The whole check of a SET_PARAMS text: strict reading (the first type or syntax error),
/// every engine bound (validateAll), the scenario against the robot's workspace, the envelope.
/// Returns every violation (at most kMaxViolations, texts valid UTF-8 within the link's
/// limits); when empty, `accepted` holds the set read. Pure: opens no file, throws nothing but
/// std::bad_alloc.
std::vector<link::ParamViolation> checkUpload(std::string_view text, const ParamSet& controllerOwn,
                                              const EnvelopeConfig& config, ParamSet& accepted);

/// A violation whose texts are made valid UTF-8 (bad bytes as U+FFFD) and clipped to the link's
/// limit (kMaxViolationTextBytes), and whose value is compact JSON: `valueText` as JSON if it is
/// JSON, else as a JSON string.
link::ParamViolation makeViolation(std::string_view field, std::string_view bound,
                                   std::string_view valueText, std::string_view message);

}  // namespace fivebar::controller
