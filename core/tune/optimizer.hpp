#pragma once
// The tuner (issue #18, `fivebar tune`): minimizes an objective of the Section V metrics over a
// few schema fields of a parameter set, in one mode, over one or several scenarios (robust
// tuning: the worst case over the scenarios is minimized), subject to constraints. Method: a
// coarse grid in log space over the fields' bounds, then a local refinement (Nelder-Mead in the
// log of the fields) from the best few grid points; deterministic. docs/tuning.md gives the
// equations, how divergence islands and plateaus are handled, and what is guaranteed (the
// result is never worse than the best grid point, and it satisfies every constraint, or the
// result says that no feasible point was found).

#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/params/param_set.hpp"
#include "core/tune/sweep.hpp"

namespace fivebar::tune {

/// An objective: sum of weight * metric ("cycle_time", "0.7*cycle_time+300*d_max"). Metric
/// names: those of metricNames() (d_max, area, d_lat_max, dxd_max, delta_max, cycle_time,
/// t_sat), in SI units.
struct Objective {
  std::vector<std::pair<double, std::string>> terms;
  std::string text() const;
};
/// Throws ParamError naming `option` for an unknown metric or a malformed expression.
Objective parseObjective(const std::string& expr, const std::string& option = "--objective");

/// A constraint: a metric bound ("d_max<=0.002", "cycle_time<1.2"), "no_limit_cycle" or
/// "no_divergence".
struct Constraint {
  enum class Kind { MetricBound, NoLimitCycle, NoDivergence } kind = Kind::MetricBound;
  std::string metric;
  bool less = true;  ///< <= (true) or >= (false)
  double bound = 0;
  std::string text;  ///< as given
};
Constraint parseConstraint(const std::string& expr, const std::string& option = "--constraint");

struct TuneSpec {
  ParamSet base;  ///< the start set (scenario as given)
  AwMode mode = AwMode::Awca;
  std::optional<PlantType> plant;
  std::vector<std::string> over;  ///< the fields tuned (Number fields or pair elements)
  Objective objective;
  std::vector<ScenarioParams> scenarios;    ///< empty: the base set's scenario; each inlined
  std::vector<std::string> scenario_names;  ///< for the report
  std::vector<Constraint> constraints;
  int grid_per_axis = 0;  ///< 0: chosen from the number of fields (docs/tuning.md)
  int refine_starts = 3;  ///< the best few grid points refined
  int max_runs = 0;       ///< 0: a default budget
  /// Search box per field: [lo, hi]; empty: from the schema bounds (clipped to a finite,
  /// documented range where the schema is open-ended).
  std::vector<std::pair<double, double>> box;
};

/// One evaluated set (a grid point or a refinement step).
struct TuneEval {
  std::vector<double> x;                                       ///< the fields' values
  double objective = std::numeric_limits<double>::infinity();  ///< worst case over scenarios
  bool feasible = false;  ///< every constraint holds in every scenario, and the set is valid
  std::string why;        ///< the first violated constraint (scenario named), or the bound
};

struct TuneResult {
  ParamSet best;  ///< a complete set: base with the fields at the optimum
  TuneEval optimum;
  TuneEval start;      ///< the base set's own values
  TuneEval best_grid;  ///< the best point of the coarse grid
  long runs = 0;       ///< closed-loop runs made (points x scenarios)
  bool cancelled = false;
  std::vector<TuneEval> history;  ///< every evaluation, in order
};

struct TuneCallbacks {
  std::function<void(long runs_done, long runs_budget, const TuneEval& best_so_far)> progress{};
  std::function<bool()> cancel{};
};

/// The objective and feasibility of the base set with the fields set to x.
TuneEval evaluateTune(const TuneSpec& s, const std::vector<double>& x);
/// Runs the grid and the refinement (threads <= 0: all cores for the grid).
TuneResult runTune(const TuneSpec& s, const TuneCallbacks& cb = {}, int threads = 0);

}  // namespace fivebar::tune
