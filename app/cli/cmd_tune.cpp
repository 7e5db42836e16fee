// fivebar tune: the optimizer of core/tune/optimizer.hpp on the command line (issue #18).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/cli/command.hpp"
#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"
#include "core/params/schema.hpp"
#include "core/tune/optimizer.hpp"

namespace fivebar::cli {
namespace {

constexpr std::size_t kMaxScenarios = 32;

struct TuneOpts {
  std::string params, mode, over, objective, scenarios, out, plant;
  std::vector<std::string> constraints, boxes;
  bool quiet = false;
  long max_runs = 0;
  int grid = 0;
};

/// The items of a comma-separated list; an empty item is refused naming the option.
std::vector<std::string> splitList(const std::string& list, const std::string& option,
                                   const std::string& what) {
  std::vector<std::string> items;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = list.find(',', start);
    std::string item =
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty())
      throw ParamError(option, "a comma-separated list of " + what,
                       "an empty item in \"" + shortText(list) + "\"");
    items.push_back(std::move(item));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return items;
}

/// A finite number, the whole of text; else ParamError naming the option.
double numberOption(const std::string& text, const std::string& option, const std::string& item) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    throw ParamError(option, "PATH=LO:HI with finite numbers", "\"" + shortText(item) + "\"");
  return v;
}

/// --box PATH=LO:HI for fields of --over; the others keep the default box.
void applyBoxes(tune::TuneSpec& s, const std::vector<std::string>& boxes) {
  if (boxes.empty()) return;
  std::vector<std::pair<double, double>> box;
  for (std::size_t i = 0; i < s.over.size(); ++i) {
    const tune::SearchAxis a = tune::searchAxis(s, i);
    box.emplace_back(a.lo, a.hi);
  }
  for (const std::string& b : boxes) {
    const std::size_t eq = b.find('='), colon = b.find(':', eq == std::string::npos ? 0 : eq);
    if (eq == std::string::npos || colon == std::string::npos)
      throw ParamError("--box", "PATH=LO:HI", "\"" + shortText(b) + "\"");
    const std::string path = b.substr(0, eq);
    const auto it = std::find(s.over.begin(), s.over.end(), path);
    if (it == s.over.end())
      throw ParamError("--box", "a field of --over", "\"" + shortText(path) + "\"");
    box[static_cast<std::size_t>(it - s.over.begin())] = {
        numberOption(b.substr(eq + 1, colon - eq - 1), "--box", b),
        numberOption(b.substr(colon + 1), "--box", b)};
  }
  s.box = box;
}

/// The SI unit of a metric (the optimizer's objective and constraints are in SI units).
std::string siUnit(const std::string& metric) {
  if (metric == "d_max" || metric == "d_lat_max" || metric == "overshoot") return "m";
  if (metric == "area") return "m^2";
  if (metric == "dxd_max") return "m/s";
  if (metric == "delta_max") return "m/s^2";
  return "s";
}

std::string objectiveText(const tune::TuneEval& e, const std::string& unit) {
  if (!e.feasible) return "infeasible (" + e.why + ")";
  return numberText(e.objective) + (unit.empty() ? "" : " " + unit);
}

std::string pointText(const std::vector<std::string>& over, const std::vector<double>& x) {
  std::string out;
  for (std::size_t i = 0; i < over.size() && i < x.size(); ++i) {
    const std::string u = unitOf(over[i]);
    out +=
        (out.empty() ? "" : ", ") + over[i] + " = " + numberText(x[i]) + (u.empty() ? "" : " " + u);
  }
  return out;
}

int doTune(const TuneOpts& o) {
  ParamSet p = loadParams(o.params);
  tune::TuneSpec s;
  s.mode = *modeOption(o.mode);
  s.plant = plantOption(o.plant);
  s.over = splitList(o.over, "--over", "schema paths");
  s.objective = tune::parseObjective(o.objective, "--objective");
  for (const std::string& c : o.constraints)
    s.constraints.push_back(tune::parseConstraint(c, "--constraint"));
  s.grid_per_axis = o.grid;
  s.max_runs = o.max_runs;
  std::vector<std::string> inputs = inputsOf(o.params, p);
  if (!o.scenarios.empty()) {
    const std::vector<std::string> items =
        splitList(o.scenarios, "--scenarios", "paper, mild, severe or scenario files");
    if (items.size() > kMaxScenarios)
      throw ParamError("--scenarios", "at most " + std::to_string(kMaxScenarios) + " scenarios",
                       std::to_string(items.size()));
    for (const std::string& item : items) {
      ParamSet q = p;
      if (const auto k = enumFromName<ScenarioKind>(item); k && *k != ScenarioKind::Custom) {
        q.scenario.builtin = *k;
        q.scenario.file.clear();
      } else {
        q.scenario.file = item;
        inputs.push_back(item);
      }
      s.scenarios.push_back(withScenarioInlined(q).scenario);
      s.scenario_names.push_back(item);
    }
  }
  s.base = p;
  applyBoxes(s, o.boxes);
  // The output is checked (and its temporary created) before the runs.
  AtomicFile outFile;
  outFile.open(o.out, inputs);

  tune::TuneCallbacks cb;
  long shown = -1;
  if (!o.quiet)
    cb.progress = [&shown](long done, long budget, const tune::TuneEval& best) {
      const long step = std::max<long>(1, budget / 100);
      if (done / step == shown) return;
      shown = done / step;
      std::cerr << "\rtune: " << done << "/" << budget << " runs, best "
                << (best.feasible ? numberText(best.objective) : std::string("none")) << "   "
                << std::flush;
    };
  const tune::TuneResult r = tune::runTune(s, cb);
  if (!o.quiet) std::cerr << "\n";

  const std::string unit = s.objective.terms.size() == 1 && s.objective.terms[0].first == 1
                               ? siUnit(s.objective.terms[0].second)
                               : "";
  std::string scen;
  for (const std::string& n : s.scenario_names) scen += (scen.empty() ? "" : ", ") + n;
  if (scen.empty()) scen = p.scenario.file.empty() ? name(p.scenario.builtin) : p.scenario.file;
  std::cout << "fivebar tune: mode " << s.mode << ", plant " << (s.plant ? *s.plant : p.plant.type)
            << ", objective " << s.objective.text() << " (worst case over " << scen << ")";
  for (const tune::Constraint& c : s.constraints) std::cout << ", " << c.text;
  std::cout << "\nsearch box (" << r.grid_per_axis << " grid points per axis):\n";
  for (std::size_t i = 0; i < s.over.size(); ++i)
    std::cout << "  " << s.over[i] << " in [" << std::setprecision(6) << r.box[i].first << ", "
              << r.box[i].second << "] " << unitOf(s.over[i])
              << (r.log_axis[i] ? " (log)" : " (linear)") << "\n";
  std::cout << "start set:  " << pointText(s.over, r.start.x) << "\n";
  std::cout << "objective at the start set:       " << objectiveText(r.start, unit) << "\n";
  std::cout << "objective at the best grid point: " << objectiveText(r.best_grid, unit) << " ("
            << pointText(s.over, r.best_grid.x) << ")\n";
  std::cout << "runs: " << r.runs << " (start and grid " << r.grid_runs << ", refinement "
            << r.runs - r.grid_runs << ") of a budget of " << r.budget << "\n";
  if (r.cancelled) std::cout << "cancelled: the result is the best point so far\n";
  if (!r.optimum.feasible) {
    std::cout << "no feasible point found; nothing written\n";
    return kExitFailure;
  }
  std::cout << "optimum:\n";
  for (std::size_t i = 0; i < s.over.size(); ++i) {
    const std::string u = unitOf(s.over[i]);
    std::cout << "  " << s.over[i] << " = " << numberText(r.optimum.x[i])
              << (u.empty() ? "" : " " + u) << "\n";
  }
  std::cout << "objective at the optimum:         " << objectiveText(r.optimum, unit) << "\n";
  std::cout << "metrics at the optimum (SI units):\n  " << std::left << std::setw(16) << "scenario";
  for (const std::string& m : metricNames())
    std::cout << std::setw(18) << (m + "[" + siUnit(m) + "]");
  std::cout << std::setw(18) << "objective"
            << "\n";
  for (std::size_t k = 0; k < r.optimum.per_scenario.size(); ++k) {
    const std::string sn = k < s.scenario_names.size() ? s.scenario_names[k] : scen;
    std::cout << "  " << std::setw(16) << sn;
    for (const std::string& m : metricNames()) {
      std::ostringstream c;
      c << std::setprecision(6) << metricValue(r.optimum.per_scenario[k].metrics, m);
      std::cout << std::setw(18) << c.str();
    }
    std::ostringstream c;
    c << std::setprecision(6) << r.optimum.scenario_objective[k];
    std::cout << std::setw(18) << c.str() << "\n";
  }
  std::cout << std::right;
  for (std::size_t i = 0; i < r.flat.size(); ++i) {
    if (!r.flat[i]) continue;
    const FieldSpec* f = findFieldSpec(s.over[i]);
    std::cout << "flat direction: " << s.over[i]
              << " never changed the objective on the grid (where the set was feasible); it is "
                 "kept at its start value when that stays feasible and no worse";
    if (f && !f->equation.empty()) std::cout << " [" << f->equation << ": " << f->meaning << "]";
    std::cout << "\n";
  }
  writeParamsFile(outFile, r.best);
  std::cout << "wrote " << o.out << "\n";
  return kExitOk;
}

const Registrar reg([](CLI::App& app, std::vector<std::pair<CLI::App*, Action*>>& actions) {
  static TuneOpts to;
  static Action tuneAction = [] { return doTune(to); };
  CLI::App* t = app.add_subcommand(
      "tune",
      "minimize an objective of the metrics over a few fields (a log-space grid, then "
      "Nelder-Mead; docs/tuning.md)");
  t->add_option("--params", to.params, "the start parameter set (JSON)")->required();
  t->add_option("--mode", to.mode, "linear|saturated|awcs|awca|clamping|backcalc|vector")
      ->required();
  t->add_option("--over", to.over,
                "the fields tuned: PATH[,PATH...] (Number fields or pair elements, "
                "\"anti_windup.T1,anti_windup.T2\")")
      ->required();
  t->add_option("--objective", to.objective,
                "a metric (d_max, area, d_lat_max, dxd_max, delta_max, cycle_time, t_sat, "
                "overshoot; SI "
                "units) or a weighted sum (0.7*cycle_time+300*d_max); minimized, worst case over "
                "the scenarios")
      ->required();
  t->add_option(
      "--scenarios", to.scenarios,
      "S1,S2,...: paper|mild|severe|diagonal or scenario files (default: the set's scenario)");
  t->add_option("--constraint", to.constraints,
                "METRIC<=VALUE, METRIC>=VALUE, no_limit_cycle (harmonic balance) or "
                "no_divergence (always implied); repeatable");
  t->add_option("--out", to.out, "the tuned parameter set (JSON; never one of the inputs)")
      ->required();
  t->add_option("--plant", to.plant, "ideal|model|bullet (default: the set's)");
  t->add_option("--max-runs", to.max_runs,
                "the budget of closed-loop runs (default: the grid, plus 30 (n + 1) points per "
                "refinement start, times the scenarios)");
  t->add_option("--grid", to.grid,
                "grid points per field (default 21, 9, 5, 4, 3, 3 for 1..6 fields)");
  t->add_option("--box", to.boxes,
                "PATH=LO:HI: the search interval of a field of --over (default: the schema "
                "bounds, or two decades around the start value; docs/tuning.md); repeatable");
  t->add_flag("--quiet", to.quiet, "no progress on stderr");
  actions.emplace_back(t, &tuneAction);
});

}  // namespace
}  // namespace fivebar::cli
