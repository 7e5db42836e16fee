#pragma once
// Presets: named partial parameter sets (JSON merge patches, RFC 7386) that change a few fields
// of the set they are applied to and leave the rest alone. The studio's Presets menu and
// `fivebar params --preset NAME` read this table.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params/param_set.hpp"

namespace fivebar {

struct Preset {
  std::string name;         ///< "paper"
  std::string title;        ///< "the paper's experiment" (lower case: it follows "Preset: ")
  std::string description;  ///< one line: what it sets and why
  nlohmann::json patch;     ///< merged into toJson(set); null removes a field (its default)
};

const std::vector<Preset>& presets();
/// nullptr if no preset has that name.
const Preset* findPreset(const std::string& name);
/// The set with the preset applied (validated). Throws ParamError naming "preset" for an
/// unknown name.
ParamSet applyPreset(const ParamSet& p, const std::string& name);

}  // namespace fivebar
