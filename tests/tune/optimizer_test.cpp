// The tuner (core/tune/optimizer.hpp, issue #18): objectives and constraints, the search on
// synthetic functions with known optima (minimize), the tuned set on `severe` against a 10 x 10
// grid computed independently with fivebar::simulate(), the worst case over scenarios, and
// `fivebar tune` (exit codes, the written set).

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"
#include "core/params/schema.hpp"
#include "core/sim/simulator.hpp"
#include "core/tune/optimizer.hpp"
#include "tests/robustness/robustness_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace fivebar;
using namespace fivebar::tune;

// ---- objectives and constraints ----

TEST(TuneObjective, ParsesAMetricAndAWeightedSum) {
  const Objective a = parseObjective("cycle_time");
  ASSERT_EQ(a.terms.size(), 1u);
  EXPECT_EQ(a.terms[0].first, 1.0);
  EXPECT_EQ(a.terms[0].second, "cycle_time");
  const Objective b = parseObjective(" 0.7*cycle_time + 300 * d_max - area*2e-3 ");
  ASSERT_EQ(b.terms.size(), 3u);
  EXPECT_EQ(b.terms[0], std::make_pair(0.7, std::string("cycle_time")));
  EXPECT_EQ(b.terms[1], std::make_pair(300.0, std::string("d_max")));
  EXPECT_EQ(b.terms[2], std::make_pair(-2e-3, std::string("area")));
  EXPECT_EQ(parseObjective(b.text()).terms, b.terms);
}

TEST(TuneObjective, RefusesAnUnknownMetricNamingTheOptionAndTheNames) {
  try {
    parseObjective("0.5*cycle_tme");
    FAIL() << "accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "--objective");
    EXPECT_NE(e.value().find("cycle_tme"), std::string::npos);
    for (const std::string& m : metricNames()) EXPECT_NE(e.bound().find(m), std::string::npos);
  }
  for (const char* bad : {"", "*d_max", "2*", "d_max d_max", "d_max*area", "0*d_max", "1e999*area",
                          "d_max+", "d_max;"})
    EXPECT_THROW(parseObjective(bad), ParamError) << bad;
  EXPECT_THROW(parseObjective(std::string(600, 'a')), ParamError);
}

TEST(TuneConstraint, ParsesBoundsAndTheKeywords) {
  const Constraint a = parseConstraint("d_max<=0.002");
  EXPECT_EQ(a.kind, Constraint::Kind::MetricBound);
  EXPECT_EQ(a.metric, "d_max");
  EXPECT_TRUE(a.less);
  EXPECT_FALSE(a.strict);
  EXPECT_EQ(a.bound, 0.002);
  EXPECT_TRUE(a.holds(0.002));
  EXPECT_FALSE(a.holds(0.0021));
  EXPECT_FALSE(a.holds(NAN));
  const Constraint b = parseConstraint("cycle_time > 0.5");
  EXPECT_FALSE(b.less);
  EXPECT_TRUE(b.strict);
  EXPECT_FALSE(b.holds(0.5));
  EXPECT_TRUE(b.holds(0.51));
  EXPECT_EQ(parseConstraint("no_limit_cycle").kind, Constraint::Kind::NoLimitCycle);
  EXPECT_EQ(parseConstraint("no predicted limit cycle").kind, Constraint::Kind::NoLimitCycle);
  EXPECT_EQ(parseConstraint("no divergence").kind, Constraint::Kind::NoDivergence);
  for (const char* bad : {"d_max", "<=2", "dmax<=1", "d_max<=", "d_max<=x", "d_max<=1e999",
                          "d_max<=1 2", "no_cycles"})
    EXPECT_THROW(parseConstraint(bad), ParamError) << bad;
  try {
    parseConstraint("dist<=1");
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "--constraint");
    EXPECT_NE(e.value().find("dist"), std::string::npos);
  }
}

// ---- the search on synthetic functions ----

/// A synthetic objective of (x, y) in log coordinates.
TuneEval synthetic(const std::vector<double>& x, double (*f)(double, double, bool*)) {
  TuneEval e;
  e.x = x;
  e.runs = 1;
  bool feasible = true;
  const double v = f(x[0], x[1], &feasible);
  e.feasible = feasible;
  if (feasible)
    e.objective = v;
  else
    e.why = "infeasible island";
  return e;
}

/// A shifted quadratic in log space, minimum 1 at (0.03, 2), with a plateau (x > 0.3: 9) and
/// an infeasible island between the grid's good points and the minimum.
double quadratic(double x, double y, bool* feasible) {
  const double u = std::log(x / 0.03), v = std::log(y / 2);
  const double iu = std::log(x / 0.06), iv = std::log(y / 3.5);
  if (iu * iu + iv * iv < 0.15) *feasible = false;
  if (x > 0.3) return 9;
  return 1 + u * u + 2 * v * v + 0.5 * u * v;
}

/// Rosenbrock's function in log coordinates: minimum 0 at (e, e).
double rosenbrock(double x, double y, bool*) {
  const double u = std::log(x), v = std::log(y);
  return 100 * (v - u * u) * (v - u * u) + (1 - u) * (1 - u);
}

const std::vector<SearchAxis> kBox{{1e-3, 1, true}, {0.1, 100, true}};

TEST(TuneMinimize, FindsTheMinimumOfAQuadraticPastAnIslandAndAPlateau) {
  const SearchFunction f = [](const std::vector<double>& x, const std::function<bool()>&) {
    return synthetic(x, quadratic);
  };
  SearchOptions o;
  o.grid_per_axis = 5;
  const SearchResult r = minimize(kBox, f, o);
  ASSERT_TRUE(r.best.feasible);
  EXPECT_NEAR(std::log(r.best.x[0] / 0.03), 0, 0.01) << r.best.x[0];
  EXPECT_NEAR(std::log(r.best.x[1] / 2), 0, 0.01) << r.best.x[1];
  EXPECT_NEAR(r.best.objective, 1, 1e-4);
  EXPECT_LE(r.best.objective, r.best_grid.objective);
  EXPECT_EQ(r.grid_per_axis, 5);
  EXPECT_EQ(r.grid_cost, 25);
  EXPECT_LE(r.cost, r.budget);
  EXPECT_EQ(static_cast<long>(r.history.size()), r.cost);  // every evaluation recorded
  EXPECT_EQ(r.flat, (std::vector<bool>{false, false}));
  // Some evaluation met the island, and none is counted as the optimum.
  EXPECT_TRUE(std::any_of(r.history.begin(), r.history.end(),
                          [](const TuneEval& e) { return !e.feasible; }));
}

TEST(TuneMinimize, FindsRosenbrocksMinimumInLogSpace) {
  const SearchFunction f = [](const std::vector<double>& x, const std::function<bool()>&) {
    return synthetic(x, rosenbrock);
  };
  SearchOptions o;
  o.grid_per_axis = 5;
  o.refine_budget = 900;
  const SearchResult r = minimize({{0.1, 100, true}, {0.1, 100, true}}, f, o);
  ASSERT_TRUE(r.best.feasible);
  EXPECT_NEAR(std::log(r.best.x[0]), 1, 0.02) << r.best.x[0];
  EXPECT_NEAR(std::log(r.best.x[1]), 1, 0.04) << r.best.x[1];
  EXPECT_LT(r.best.objective, 1e-3);
  EXPECT_LE(r.cost, r.budget);
}

TEST(TuneMinimize, IsDeterministicWhateverTheThreadsAndNeverWorseThanTheGrid) {
  const SearchFunction f = [](const std::vector<double>& x, const std::function<bool()>&) {
    return synthetic(x, quadratic);
  };
  SearchOptions o;
  o.grid_per_axis = 4;
  o.threads = 1;
  const SearchResult a = minimize(kBox, f, o);
  o.threads = 3;
  const SearchResult b = minimize(kBox, f, o);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) EXPECT_EQ(a.history[i].x, b.history[i].x);
  EXPECT_EQ(a.best.x, b.best.x);
  for (std::size_t i = 0; i < static_cast<std::size_t>(a.grid_cost); ++i)
    if (a.history[i].feasible) {
      EXPECT_LE(a.best.objective, a.history[i].objective);
    }
}

TEST(TuneMinimize, SaysWhichAxisIsFlat) {
  const SearchFunction f = [](const std::vector<double>& x, const std::function<bool()>&) {
    TuneEval e;
    e.x = x;
    e.runs = 1;
    e.feasible = x[1] < 0.5 * x[0] * 1000;  // a cross bound, as T2 < T1
    const double u = std::log(x[0] / 0.02);
    if (e.feasible) e.objective = u * u;
    return e;
  };
  SearchOptions o;
  o.grid_per_axis = 5;
  const SearchResult r = minimize(kBox, f, o);
  EXPECT_EQ(r.flat, (std::vector<bool>{false, true}));
  EXPECT_NEAR(std::log(r.best.x[0] / 0.02), 0, 0.01);
}

TEST(TuneMinimize, ReportsNoFeasiblePointAndStopsOnCancel) {
  const SearchFunction none = [](const std::vector<double>& x, const std::function<bool()>&) {
    TuneEval e;
    e.x = x;
    e.why = "never";
    return e;
  };
  SearchOptions o;
  o.grid_per_axis = 3;
  const SearchResult r = minimize(kBox, none, o);
  EXPECT_FALSE(r.best.feasible);
  EXPECT_EQ(r.history.size(), 9u);  // no refinement without a feasible start
  std::atomic<int> calls{0};
  const SearchFunction counted = [&](const std::vector<double>& x, const std::function<bool()>&) {
    ++calls;
    return synthetic(x, quadratic);
  };
  o.cancel = [&] { return calls.load() >= 12; };
  o.threads = 1;
  const SearchResult c = minimize(kBox, counted, o);
  EXPECT_TRUE(c.cancelled);
  EXPECT_EQ(calls.load(), 12);
  EXPECT_THROW(minimize({}, counted, o), ParamError);
  EXPECT_THROW(minimize({{0, 1, true}}, counted, o), ParamError);  // log needs lo > 0
}

// ---- the tuner on the closed loop ----

ParamSet severeSet() {
  ParamSet p;
  p.scenario.builtin = ScenarioKind::Severe;
  p.anti_windup.mode = AwMode::Awca;
  return p;
}

TuneSpec severeSpec() {
  TuneSpec s;
  s.base = severeSet();
  s.mode = AwMode::Awca;
  s.over = {"anti_windup.T1", "anti_windup.T2"};
  s.objective = parseObjective("cycle_time");
  s.box = {{0.01, 0.2}, {0.005, 0.1}};
  return s;
}

/// The cycle time of p, run directly (not through the tuner); NaN when diverged or not settled.
double cycleTime(const ParamSet& p) {
  RunOptions ro;
  ro.keep_trace = false;
  const RunResult r = simulate(p, AwMode::Awca, std::nullopt, true, ro);
  return r.metrics.diverged ? NAN : r.metrics.cycle_time;
}

TEST(TuneEvaluate, ABoundOrADivergenceIsInfeasibleNotAnError) {
  const TuneSpec s = severeSpec();
  const TuneEval bound = evaluateTune(s, {0.01, 0.02});  // T2 >= T1
  EXPECT_FALSE(bound.feasible);
  EXPECT_EQ(bound.runs, 0);
  EXPECT_NE(bound.why.find("anti_windup.T1"), std::string::npos) << bound.why;
  EXPECT_TRUE(std::isinf(bound.objective));
  const TuneEval diverged = evaluateTune(s, {0.1, 0.008});  // AWCA diverges for T2 <= 12 ms
  EXPECT_FALSE(diverged.feasible);
  EXPECT_EQ(diverged.runs, 1);
  EXPECT_NE(diverged.why.find("diverged in severe"), std::string::npos) << diverged.why;
  const TuneEval unsettled = evaluateTune(s, {1.0, 0.2});  // the robot never settles
  EXPECT_FALSE(unsettled.feasible);
  EXPECT_NE(unsettled.why.find("cycle_time not reached"), std::string::npos) << unsettled.why;
  TuneSpec bad = s;
  bad.over = {"anti_windup.T3", "anti_windup.T2"};
  try {
    evaluateTune(bad, {0.1, 0.02});
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "--over");
    EXPECT_NE(e.value().find("anti_windup.T3"), std::string::npos);
  }
  bad.over = {"anti_windup.mode", "anti_windup.T2"};
  EXPECT_THROW(evaluateTune(bad, {0.1, 0.02}), ParamError);
}

TEST(TuneSevere, AwcaOverT1T2IsNoWorseThanTheBestOfAnIndependent10x10Grid) {
  TuneSpec s = severeSpec();
  s.grid_per_axis = 4;
  s.refine_starts = 2;
  s.max_runs = 90;
  const TuneResult r = runTune(s, {}, 2);
  ASSERT_TRUE(r.optimum.feasible) << r.optimum.why;
  EXPECT_LE(r.runs, 90);
  // The 10 x 10 grid of the same region, in log space, run directly.
  double bestGrid = INFINITY;
  int ran = 0;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const double t1 = 0.01 * std::pow(0.2 / 0.01, i / 9.0);
      const double t2 = 0.005 * std::pow(0.1 / 0.005, j / 9.0);
      if (!(t2 < t1)) continue;  // eq. (14): 0 < T2 < T1
      ParamSet p = severeSet();
      p.anti_windup.T1 = t1;
      p.anti_windup.T2 = t2;
      const double c = cycleTime(p);
      ++ran;
      if (std::isfinite(c)) bestGrid = std::min(bestGrid, c);
    }
  ASSERT_GT(ran, 40);
  ASSERT_TRUE(std::isfinite(bestGrid));
  EXPECT_LE(r.optimum.objective, bestGrid);
  // The returned set runs to the reported objective, bit for bit.
  EXPECT_EQ(cycleTime(r.best), r.optimum.objective);
  EXPECT_EQ(r.best.anti_windup.T1, r.optimum.x[0]);
  EXPECT_EQ(r.best.anti_windup.T2, r.optimum.x[1]);
  // Only the tuned fields differ from the start set.
  ParamSet back = r.best;
  back.anti_windup.T1 = s.base.anti_windup.T1;
  back.anti_windup.T2 = s.base.anti_windup.T2;
  EXPECT_EQ(toJson(back), toJson(s.base));
  // T1 changes no path metric (eq. 14): a flat direction; T2 is not.
  EXPECT_EQ(r.flat, (std::vector<bool>{true, false}));
  EXPECT_FALSE(r.start.feasible);  // the default T2 = 1.75 ms diverges on severe
  EXPECT_LE(r.optimum.objective, r.best_grid.objective);
}

TEST(TuneSevere, TheWorstCaseOverScenariosIsMinimized) {
  TuneSpec s = severeSpec();
  s.base.scenario.builtin = ScenarioKind::Paper;
  ScenarioParams paper = s.base.scenario, severe = s.base.scenario;
  severe.builtin = ScenarioKind::Severe;
  s.scenarios = {paper, severe};
  s.scenario_names = {"paper", "severe"};
  s.grid_per_axis = 3;
  s.refine_starts = 1;
  s.max_runs = 80;
  const TuneResult r = runTune(s, {}, 2);
  ASSERT_TRUE(r.optimum.feasible) << r.optimum.why;
  ASSERT_EQ(r.optimum.scenario_objective.size(), 2u);
  ParamSet p = r.best, q = r.best;
  p.scenario = paper;
  q.scenario = severe;
  const double cp = cycleTime(p), cs = cycleTime(q);
  EXPECT_EQ(r.optimum.scenario_objective[0], cp);
  EXPECT_EQ(r.optimum.scenario_objective[1], cs);
  EXPECT_EQ(r.optimum.objective, std::max(cp, cs));
  // Every feasible evaluation's objective is its worst case, and none beat the optimum.
  for (const TuneEval& e : r.history) {
    if (!e.feasible) continue;
    EXPECT_EQ(e.objective,
              *std::max_element(e.scenario_objective.begin(), e.scenario_objective.end()));
    EXPECT_LE(r.optimum.objective, e.objective);
  }
}

TEST(TuneSevere, ProgressIsReportedAndCancelStopsTheTuning) {
  TuneSpec s = severeSpec();
  s.grid_per_axis = 4;
  s.max_runs = 50;
  long calls = 0, lastDone = 0, budget = 0;
  TuneCallbacks cb;
  cb.progress = [&](long done, long b, const TuneEval&) {
    ++calls;
    EXPECT_GE(done, lastDone);
    lastDone = done;
    budget = b;
  };
  std::atomic<bool> stop{false};
  cb.cancel = [&] { return stop.load(); };
  const TuneResult full = runTune(s, cb, 1);
  EXPECT_FALSE(full.cancelled);
  EXPECT_GT(calls, 10);
  EXPECT_EQ(lastDone, full.runs);
  EXPECT_EQ(budget, full.budget);
  EXPECT_LE(full.runs, full.budget);
  // Cancelled after a few runs: stopped early, the points done kept.
  cb.progress = [&](long done, long, const TuneEval&) {
    if (done >= 5) stop = true;
  };
  const TuneResult part = runTune(s, cb, 1);
  EXPECT_TRUE(part.cancelled);
  EXPECT_LE(part.runs, 6);
  EXPECT_FALSE(part.history.empty());
}

// ---- fivebar tune ----

using robustness::Scratch;

/// `fivebar ARGS` in the scratch directory, bounded in time and memory; stdout and stderr.
struct CliResult {
  int code = -1;
  std::string out;
};
CliResult runCli(const Scratch& s, const std::string& args) {
  const robustness::RunResult r = s.run(Scratch::cli(args));
  return {r.code, r.out + r.err};
}

/// The value printed as "  PATH = VALUE UNIT" after "optimum:".
double printedOptimum(const std::string& out, const std::string& path) {
  const std::size_t at = out.find("\noptimum:\n");
  if (at == std::string::npos) return NAN;
  const std::size_t line = out.find("\n  " + path + " = ", at);
  if (line == std::string::npos) return NAN;
  return std::strtod(out.c_str() + line + 3 + path.size() + 3, nullptr);
}

TEST(TuneCli, RefusesAnUnknownPathAMetricAndAConstraintWithExit2) {
  Scratch s;
  writeParamsFile((s / "p.json").string(), severeSet());
  const std::string common = "tune --params p.json --mode awca --out t.json ";
  CliResult r = runCli(s, common + "--over anti_windup.T1,anti_windup.T9 --objective cycle_time");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("anti_windup.T9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--over"), std::string::npos) << r.out;
  r = runCli(s, common + "--over anti_windup.mode --objective cycle_time");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("anti_windup.mode"), std::string::npos) << r.out;
  r = runCli(s, common + "--over anti_windup.T2 --objective 'cycle_time+2*d_maxx'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("d_maxx"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cycle_time, t_sat"), std::string::npos) << r.out;  // the names listed
  r = runCli(s, common + "--over anti_windup.T2 --objective cycle_time --constraint 'd_max<=big'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--constraint"), std::string::npos) << r.out;
  r = runCli(s, common + "--over anti_windup.T2 --objective cycle_time --scenarios paper,,severe");
  EXPECT_EQ(r.code, 2) << r.out;
  r = runCli(s, common + "--over anti_windup.T2 --objective cycle_time --max-runs 3");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--max-runs"), std::string::npos) << r.out;
  r = runCli(s,
             common + "--over anti_windup.T2 --objective cycle_time --box anti_windup.T1=0.01:0.1");
  EXPECT_EQ(r.code, 2) << r.out;  // a box of a field not tuned
  EXPECT_NE(r.out.find("--box"), std::string::npos) << r.out;
  r = runCli(s,
             common + "--over anti_windup.T1 --objective cycle_time --box anti_windup.T1=0.01:20");
  EXPECT_EQ(r.code, 2) << r.out;  // beyond the schema's bound (T1 <= 10 s)
  EXPECT_NE(r.out.find("anti_windup.T1"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(s / "t.json"));
}

TEST(TuneCli, WritesTheTunedSetThatReadsBackAsTheReportedOptimum) {
  Scratch s;
  const ParamSet base = severeSet();
  writeParamsFile((s / "p.json").string(), base);
  const CliResult r =
      runCli(s,
             "tune --params p.json --mode awca --over anti_windup.T1,anti_windup.T2 "
             "--objective cycle_time --scenarios severe --grid 5 --max-runs 60 --quiet "
             "--out t.json");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* want : {"objective at the start set", "objective at the optimum",
                           "runs: ", "flat direction: anti_windup.T1", "severe"})
    EXPECT_NE(r.out.find(want), std::string::npos) << want << "\n" << r.out;
  const ParamSet t = readParamsFile((s / "t.json").string());
  EXPECT_EQ(t.anti_windup.T1, printedOptimum(r.out, "anti_windup.T1")) << r.out;
  EXPECT_EQ(t.anti_windup.T2, printedOptimum(r.out, "anti_windup.T2")) << r.out;
  EXPECT_TRUE(std::isfinite(cycleTime(t)));
  ParamSet back = t;
  back.anti_windup.T1 = base.anti_windup.T1;
  back.anti_windup.T2 = base.anti_windup.T2;
  EXPECT_EQ(toJson(back), toJson(base));
  // An output that is an input is refused, and the input is kept.
  const CliResult again =
      runCli(s,
             "tune --params p.json --mode awca --over anti_windup.T2 --objective cycle_time "
             "--quiet --out p.json");
  EXPECT_NE(again.code, 0) << again.out;
  EXPECT_EQ(toJson(readParamsFile((s / "p.json").string())), toJson(base));
}

}  // namespace
