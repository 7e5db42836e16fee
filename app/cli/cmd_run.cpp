// fivebar params | run | compare
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/cli/command.hpp"
#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/param_files.hpp"
#include "core/io/trace_file.hpp"
#include "core/params/param_json.hpp"
#include "core/params/presets.hpp"
#include "core/params/schema.hpp"
#include "core/sim/simulator.hpp"

namespace fivebar::cli {
namespace {

struct RunOpts {
  std::string params, mode, plant, scenario, trace, metrics;
};
struct CompareOpts {
  std::string params, scenario, plant, json, normalize = "saturated", modes;
};

std::string cell(double v, const std::string& name) {
  std::ostringstream s;
  if (!std::isfinite(v)) return "not reached";
  if (name == "d_max" || name == "d_lat_max" || name == "overshoot")
    s << std::fixed << std::setprecision(3) << v * 1e3;
  else if (name == "area")
    s << std::fixed << std::setprecision(2) << v * 1e6;
  else
    s << std::fixed << std::setprecision(3) << v;
  return s.str();
}

struct ParamsOpts {
  std::string preset, params;
  bool schema = false, markdown = false, presets = false;
};

int doParams(const ParamsOpts& o) {
  if (o.schema) {
    std::cout << schemaJson().dump(2) << "\n";
  } else if (o.markdown) {
    for (const std::string& sec : schemaSections())
      std::cout << "### `" << (sec.empty() ? "(top level)" : sec) << "`\n\n"
                << schemaMarkdown(sec) << "\n";
  } else if (o.presets) {
    for (const Preset& pr : presets())
      std::cout << pr.name << "\t" << pr.title << ": " << pr.description << "\n";
  } else {
    ParamSet p = loadParams(o.params);
    if (!o.preset.empty()) p = applyPreset(p, o.preset);
    std::cout << toJson(p).dump(2) << "\n";
  }
  return kExitOk;
}

int doRun(const RunOpts& o) {
  ParamSet p = loadParams(o.params);
  applyScenario(p, o.scenario);
  // The outputs are checked (and their temporaries created) before the run: a refused target
  // costs no simulation. No trace in memory: the metrics accumulate as the run goes, and
  // --trace streams each row to the file (committed when the run is over).
  const std::vector<std::string> inputs = inputsOf(o.params, p);
  std::unique_ptr<TraceCsvWriter> traceFile;
  AtomicFile metricsFile;
  if (!o.trace.empty()) traceFile = std::make_unique<TraceCsvWriter>(o.trace, inputs);
  if (!o.metrics.empty()) metricsFile.open(o.metrics, inputs);
  RunOptions ro;
  ro.keep_trace = false;
  if (traceFile) ro.row_sink = [&traceFile](const Trace::Row& row) { traceFile->row(row); };
  Simulation sim(withScenarioInlined(p), modeOption(o.mode), plantOption(o.plant), true, ro);
  sim.run();
  if (traceFile) traceFile->commit();
  const RunResult r{sim.mode(), sim.params().plant.type, {}, sim.metrics(), sim.samples()};
  const nlohmann::json mj = {{"mode", r.mode},
                             {"plant", r.plant},
                             {"params_hash", paramsHash(p)},
                             {"metrics", toJson(r.metrics)}};
  if (metricsFile.isOpen()) {
    metricsFile.write(mj.dump(2) + "\n");
    metricsFile.commit();
  }
  std::cout << "mode " << r.mode << ", plant " << r.plant << ", " << r.samples << " samples\n";
  if (r.metrics.diverged) {
    std::cout << "DIVERGED: " << r.metrics.reason << "\n";
  } else {
    for (const auto& n : metricNames())
      std::cout << "  " << std::left << std::setw(20) << metricLabel(n) << std::right
                << std::setw(12) << cell(metricValue(r.metrics, n), n) << " " << metricUnit(n)
                << "\n";
  }
  return kExitOk;
}

int doCompare(const CompareOpts& o) {
  ParamSet p = loadParams(o.params);
  applyScenario(p, o.scenario);
  AtomicFile jsonFile;
  if (!o.json.empty()) jsonFile.open(o.json, inputsOf(o.params, p));
  const std::vector<AwMode> modes = o.modes.empty() ? allModes() : modeList(o.modes);
  const AwMode normalize = parseEnum<AwMode>(o.normalize, "--normalize");
  const auto runs = simulateModes(withScenarioInlined(p), modes, plantOption(o.plant), 0, false);
  // Normalization reference (the paper's Fig. 14 normalizes to the saturated linear case (b)).
  int ref = -1;
  for (size_t i = 0; i < runs.size(); ++i)
    if (runs[i].mode == normalize) ref = static_cast<int>(i);
  if (ref < 0)
    throw ParamError("--normalize", "one of the compared modes", "\"" + o.normalize + "\"");
  std::string note;
  if (runs[ref].metrics.diverged) {
    note = "(" + o.normalize + " diverged: normalized to linear instead)";
    for (size_t i = 0; i < runs.size(); ++i)
      if (runs[i].mode == AwMode::Linear && !runs[i].metrics.diverged) ref = static_cast<int>(i);
  }
  const std::string& plant = name(runs.front().plant);
  std::cout << "FIVEBAR comparison (paper Fig. 14): scenario "
            << (p.scenario.file.empty() ? name(p.scenario.builtin) : p.scenario.file) << ", plant "
            << plant << ", normalized to " << runs[ref].mode << " " << note << "\n\n";
  std::cout << std::left << std::setw(24) << "metric [unit]";
  for (const auto& r : runs) std::cout << std::right << std::setw(19) << r.mode;
  std::cout << "\n";
  nlohmann::json jr = nlohmann::json::array();
  for (const auto& n : metricNames()) {
    std::cout << std::left << std::setw(24) << (metricLabel(n) + " [" + metricUnit(n) + "]");
    const double base = runs[ref].metrics.diverged ? NAN : metricValue(runs[ref].metrics, n);
    for (const auto& r : runs) {
      std::string c;
      if (r.metrics.diverged) {
        std::ostringstream s;
        s << "diverged@" << std::fixed << std::setprecision(3) << r.metrics.t_diverged << "s";
        c = s.str();
      } else {
        const double v = metricValue(r.metrics, n);
        c = cell(v, n);
        if (std::isfinite(v) && std::isfinite(base) && base > 0) {
          // A near-zero base (awca's area on the ideal plant) would print absurd ratios.
          std::ostringstream s;
          if (v / base > 9999)
            s << ">1e4";
          else
            s << std::fixed << std::setprecision(2) << v / base;
          c += " (" + s.str() + ")";
        }
      }
      std::cout << std::right << std::setw(19) << c;
    }
    std::cout << "\n";
  }
  for (const auto& r : runs) {
    nlohmann::json m = toJson(r.metrics);
    jr.push_back({{"mode", r.mode}, {"metrics", m}});
    if (r.metrics.diverged) std::cout << "\n" << r.mode << ": " << r.metrics.reason;
  }
  std::cout << "\n";
  if (!o.json.empty()) {
    nlohmann::json j{
        {"plant", plant},
        {"scenario", p.scenario.file.empty() ? name(p.scenario.builtin) : p.scenario.file},
        {"normalized_to", runs[ref].mode},
        {"params_hash", paramsHash(p)},
        {"runs", jr}};
    jsonFile.write(j.dump(2) + "\n");
    jsonFile.commit();
  }
  return kExitOk;
}

const Registrar reg([](CLI::App& app, std::vector<std::pair<CLI::App*, Action*>>& actions) {
  static ParamsOpts po;
  static Action params = [] { return doParams(po); };
  CLI::App* pa = app.add_subcommand(
      "params", "print the default parameter set (JSON), a preset of it, or the schema");
  pa->add_option("--params", po.params, "start from this parameter set instead of the defaults");
  pa->add_option("--preset", po.preset, "apply a named preset (fivebar params --list-presets)");
  pa->add_flag("--list-presets", po.presets, "list the presets: name, title, what they set");
  pa->add_flag("--schema", po.schema,
               "print the parameter schema (every field: path, type, unit, default, bounds, "
               "equation, meaning) as JSON");
  pa->add_flag("--schema-markdown", po.markdown,
               "print the schema as the field tables of docs/parameters.md");
  actions.emplace_back(pa, &params);

  static RunOpts ro;
  static Action run = [] { return doRun(ro); };
  CLI::App* r = app.add_subcommand("run", "simulate one anti-windup mode on a scenario");
  r->add_option("--params", ro.params, "parameter set (JSON); defaults if omitted");
  r->add_option("--mode", ro.mode,
                "linear|saturated|awcs|awca|clamping|backcalc|vector (default: the set's)");
  r->add_option("--plant", ro.plant, "ideal|model|bullet (default: the set's)");
  r->add_option("--scenario", ro.scenario, "paper|mild|severe|diagonal or a scenario JSON file");
  r->add_option("--trace", ro.trace, "write the trace CSV (one row per controller sample)");
  r->add_option("--metrics", ro.metrics, "write the metrics JSON");
  actions.emplace_back(r, &run);

  static CompareOpts co;
  static Action cmp = [] { return doCompare(co); };
  CLI::App* c = app.add_subcommand("compare", "run every mode and print the paper's Fig. 14 table");
  c->add_option("--params", co.params, "parameter set (JSON); defaults if omitted");
  c->add_option("--scenario", co.scenario, "paper|mild|severe|diagonal or a scenario JSON file");
  c->add_option("--plant", co.plant, "ideal|model|bullet (default: the set's)");
  c->add_option("--json", co.json, "write the table as JSON");
  c->add_option("--normalize", co.normalize,
                "mode to normalize to (default saturated, as Fig. 14)");
  c->add_option("--modes", co.modes, "comma-separated modes (default: all)");
  actions.emplace_back(c, &cmp);
});

}  // namespace
}  // namespace fivebar::cli
