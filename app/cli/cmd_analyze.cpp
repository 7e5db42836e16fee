// fivebar analyze: the frequency-domain analysis of the design (core/analysis): eq. (12) values,
// the anti-windup filters (continuous and discrete), norms (eq. 17, 21), margins, the harmonic
// balance of eq. (16) per mode and view, with the JSON and the loci CSV on request.
#include <iostream>
#include <sstream>

#include "app/cli/command.hpp"
#include "core/analysis/analysis.hpp"
#include "core/common/error.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::cli {
namespace {

struct AnalyzeOpts {
  std::string params, json, loci, modes, realization = "KA";
  bool sampled = false;
  std::vector<double> direction;
};

int doAnalyze(const AnalyzeOpts& o) {
  const ParamSet p = loadParams(o.params);
  analysis::AnalysisOptions ao;
  ao.sampled = o.sampled;
  if (o.realization != "KA" && o.realization != "KD")  // named as the option, before any work
    throw ParamError("--realization", "KA (K_D = 0, as the controller) or KD (K_A = 0)",
                     "\"" + shortText(o.realization) + "\"");
  ao.realization = o.realization;
  if (!o.modes.empty()) {
    ao.modes.clear();
    if (o.modes == "all")
      ao.modes = allModes();
    else
      ao.modes = modeList(o.modes);
  }
  if (!o.direction.empty()) {
    if (o.direction.size() != 2)
      throw ParamError("--direction", "two numbers (dx dy)",
                       std::to_string(o.direction.size()) + " numbers");
    ao.direction = Vec2(o.direction[0], o.direction[1]);
  }
  const analysis::AnalysisResult r = analysis::analyze(p, ao);
  std::cout << analysis::report(r);
  if (!o.json.empty()) {
    nlohmann::json j = analysis::toJson(r);
    j["params_hash"] = paramsHash(p);
    writeFileAtomic(o.json, j.dump(2) + "\n", {o.params});
    std::cout << "\nwrote " << o.json << "\n";
  }
  if (!o.loci.empty()) {
    writeFileAtomic(o.loci, analysis::lociCsv(r), {o.params});
    std::cout << (o.json.empty() ? "\n" : "") << "wrote " << o.loci << "\n";
  }
  return kExitOk;
}

const Registrar reg([](CLI::App& app, std::vector<std::pair<CLI::App*, Action*>>& actions) {
  static AnalyzeOpts ao;
  static Action run = [] { return doAnalyze(ao); };
  CLI::App* a = app.add_subcommand(
      "analyze", "frequency-domain analysis: loci, harmonic balance, norms, margins");
  a->add_option("--params", ao.params, "parameter set (JSON); defaults if omitted");
  a->add_option("--json", ao.json, "write the analysis as JSON");
  a->add_option("--loci", ao.loci,
                "write the loci of -L_v as CSV (mode, view, sampled, w, re, im)");
  a->add_flag("--sampled", ao.sampled,
              "also analyze the sampled loop (z = e^{jwTs}, zero-order hold)");
  a->add_option("--modes", ao.modes, "comma-separated modes or 'all' (default: linear,awcs,awca)");
  a->add_option("--direction", ao.direction,
                "direction of motion for Gamma, eq. (18) (default 0.3 0.15)")
      ->expected(2);
  a->add_option("--realization", ao.realization, "KA (K_D = 0, as the controller) or KD (K_A = 0)");
  actions.emplace_back(a, &run);
});

}  // namespace
}  // namespace fivebar::cli
