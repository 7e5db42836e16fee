// fivebar: the command line tool of the FIVEBAR Anti-Windup Studio.
#include <iostream>
#include <memory>

#include "app/cli/command.hpp"
#include "core/common/error.hpp"
#include "core/common/utf8.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::cli {

std::vector<std::function<void(CLI::App&, std::vector<std::pair<CLI::App*, Action*>>&)>>&
Registry::all() {
  static std::vector<std::function<void(CLI::App&, std::vector<std::pair<CLI::App*, Action*>>&)>> r;
  return r;
}

ParamSet loadParams(const std::string& path) {
  return path.empty() ? ParamSet{} : readParamsFile(path);
}

std::optional<AwMode> modeOption(const std::string& s, const std::string& option) {
  if (s.empty()) return std::nullopt;
  return parseEnum<AwMode>(s, option);
}

std::optional<PlantType> plantOption(const std::string& s, const std::string& option) {
  if (s.empty()) return std::nullopt;
  return parseEnum<PlantType>(s, option);
}

std::vector<AwMode> modeList(const std::string& list, const std::string& option) {
  std::vector<AwMode> modes;
  size_t start = 0;
  for (;;) {
    const size_t comma = list.find(',', start);
    const std::string item =
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty())
      throw ParamError(option, "a comma-separated list of " + enumNameList<AwMode>(),
                       "an empty item in \"" + list + "\"");
    modes.push_back(parseEnum<AwMode>(item, option));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return modes;
}

}  // namespace fivebar::cli

int main(int argc, char** argv) {
  using namespace fivebar;
  checkStdoutAtExit("fivebar");  // a failed write to stdout (> /dev/full) exits 1 with the reason
  CLI::App app{
      "fivebar: simulate, compare, analyze and export anti-windup control of the FIVEBAR "
      "parallel robot (Wobbe, Nguyen, Schumacher)"};
  app.set_version_flag("--version", "fivebar " FIVEBAR_VERSION, "Print the version and exit");
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, cli::Action*>> actions;
  for (auto& reg : cli::Registry::all()) reg(app, actions);
  // A first word that is neither an option nor a command: name it and list the commands
  // (CLI11 alone says only "A subcommand is required").
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->check_name(word);
    }
    if (!known) {
      std::cerr << "fivebar: bad input: unknown command \"" << shortText(word)
                << "\" (commands: " << names << "; fivebar --help)\n";
      return cli::kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return cli::kExitBadInput;
  }
  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) return (*action)();
  } catch (const ParamError& e) {
    std::cerr << "fivebar: bad input: " << toPrintableText(e.what(), true) << "\n";
    return cli::kExitBadInput;
  } catch (const KinematicsError& e) {
    std::cerr << "fivebar: bad input: " << toPrintableText(e.what(), true) << "\n";
    return cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "fivebar: failed: " << toPrintableText(e.what(), true) << "\n";
    return cli::kExitFailure;
  }
  return cli::kExitFailure;
}
