#pragma once
// Sub-commands of `fivebar` register themselves (one file per command group), so that a new
// command is a new file. Exit codes: 0 success, 2 bad input (with the message), 1 failure.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/params/param_set.hpp"

namespace fivebar::cli {

inline constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2;

/// A sub-command's body; throws ParamError (exit 2) or anything else (exit 1).
using Action = std::function<int()>;

struct Registry {
  static std::vector<std::function<void(CLI::App&, std::vector<std::pair<CLI::App*, Action*>>&)>>&
  all();
};

struct Registrar {
  explicit Registrar(
      std::function<void(CLI::App&, std::vector<std::pair<CLI::App*, Action*>>&)> f) {
    Registry::all().push_back(std::move(f));
  }
};

/// The parameter set of --params (or the defaults when the path is empty).
ParamSet loadParams(const std::string& path);

/// --scenario: a built-in scenario by name (paper, mild, severe) or a scenario file (read when
/// the set is inlined, withScenarioInlined). Empty: the set's own.
inline void applyScenario(ParamSet& p, const std::string& s) {
  if (s.empty()) return;
  if (const auto k = enumFromName<ScenarioKind>(s); k && *k != ScenarioKind::Custom) {
    p.scenario.builtin = *k;
    p.scenario.file.clear();
  } else {
    p.scenario.file = s;  // a scenario file
  }
}

/// The files a command reads: the --params file and the scenario file the set names. An output
/// that is one of them is refused (AtomicFile's inputsToProtect), never overwritten.
inline std::vector<std::string> inputsOf(const std::string& paramsPath, const ParamSet& p) {
  return {paramsPath, p.scenario.file};
}

/// An option's mode or plant by name; nullopt for an empty string (the set's own). Throws
/// ParamError naming the option for another name.
std::optional<AwMode> modeOption(const std::string& s, const std::string& option = "--mode");
std::optional<PlantType> plantOption(const std::string& s, const std::string& option = "--plant");
/// A comma-separated list of modes ("awcs,awca"); an empty item or an unknown name is refused
/// naming the option and the item.
std::vector<AwMode> modeList(const std::string& list, const std::string& option = "--modes");

}  // namespace fivebar::cli
