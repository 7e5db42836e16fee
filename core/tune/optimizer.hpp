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
/// t_sat, overshoot), in SI units.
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
  bool less = true;     ///< <= (true) or >= (false)
  bool strict = false;  ///< < or > (rather than <= or >=)
  double bound = 0;
  std::string text;  ///< as given
  /// True when the value satisfies the bound (NaN never does).
  bool holds(double v) const;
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
  bool feasible = false;   ///< every constraint holds in every scenario, and the set is valid
  std::string why;         ///< the first violated constraint (scenario named), or the bound
  long runs = 0;           ///< closed-loop runs this evaluation made (0: refused by a bound)
  bool cancelled = false;  ///< stopped by the cancel callback (the evaluation is not used)
  /// Per scenario evaluated (in the spec's order; an infeasible set stops at the first
  /// scenario that makes it so): the run's result and the objective there.
  std::vector<PointResult> per_scenario;
  std::vector<double> scenario_objective;
};

struct TuneResult {
  ParamSet best;  ///< a complete set: base with the fields at the optimum (base if infeasible)
  TuneEval optimum;
  TuneEval start;      ///< the base set's own values
  TuneEval best_grid;  ///< the best point of the coarse grid
  long runs = 0;       ///< closed-loop runs made (points x scenarios)
  bool cancelled = false;
  /// Every evaluation, in order, without its per_scenario results (optimum, start and
  /// best_grid keep theirs): the memory stays bounded whatever the budget.
  std::vector<TuneEval> history;
  std::vector<std::pair<double, double>> box;  ///< the search box used, per field
  std::vector<bool> log_axis;                  ///< per field: searched in log coordinates
  int grid_per_axis = 0;                       ///< the grid used
  long grid_runs = 0;                          ///< runs of the start set and the grid
  /// Per field: true when no line of the grid along that field changed the objective (a flat
  /// direction, as T1 on the path: eq. 14). Such a field is put back to its start value when
  /// that keeps the optimum feasible and no worse.
  std::vector<bool> flat;
  long budget = 0;  ///< the run budget used
};

struct TuneCallbacks {
  std::function<void(long runs_done, long runs_budget, const TuneEval& best_so_far)> progress{};
  std::function<bool()> cancel{};
};

/// The objective and feasibility of the base set with the fields set to x. Throws ParamError
/// for a bad spec (an unknown or non-numeric path, no field, a bad scenario); a set that a
/// bound refuses (T2 >= T1), a diverged run, an objective metric not reached (cycle_time NaN)
/// or a violated constraint is infeasible (objective +inf), not an error.
TuneEval evaluateTune(const TuneSpec& s, const std::vector<double>& x);
/// Runs the grid and the refinement (threads <= 0: all cores for the grid and the restarts).
/// Throws ParamError for a bad spec (as evaluateTune; a box outside the schema bounds; a
/// budget smaller than the grid).
TuneResult runTune(const TuneSpec& s, const TuneCallbacks& cb = {}, int threads = 0);

// ---- The search itself, on any function (the seam runTune uses; tests drive it directly) ----

inline constexpr int kMaxTuneFields = 6;
inline constexpr long kMaxGridPoints = 20000;
inline constexpr long kMaxTuneRuns = 100000;  ///< about an hour on two cores

/// One axis of the search box: x in [lo, hi], searched in the unit coordinate
/// u = ln(x/lo)/ln(hi/lo) (log, lo > 0) or u = (x - lo)/(hi - lo).
struct SearchAxis {
  double lo = 0, hi = 1;
  bool log = false;
  double toX(double u) const;
  double toU(double x) const;
};

/// The search box of field i: s.box[i] when s.box is given (checked against the schema's
/// bounds), else the default of docs/tuning.md ("The tuner"): the schema bounds when finite, > 0
/// and at most four decades wide, else two decades either side of the start value, clipped to
/// the bounds (a cross bound against a field not tuned, T2 < T1, is a bound here).
SearchAxis searchAxis(const TuneSpec& s, std::size_t i);

/// The function searched: the evaluation of a point x, polling `cancel`; its `runs` is its
/// cost (counted against the budget). Must be deterministic and thread-safe.
using SearchFunction =
    std::function<TuneEval(const std::vector<double>& x, const std::function<bool()>& cancel)>;

struct SearchOptions {
  int grid_per_axis = 0;  ///< 0: defaultGridPerAxis(number of axes)
  int refine_starts = 3;  ///< Nelder-Mead runs from the best few grid points
  /// The cost the refinement may spend (runs; the grid is always complete). < 0: 30 (n + 1)
  /// evaluations per start at `cost_per_eval` each; 0: no refinement.
  long refine_budget = -1;
  long cost_per_eval = 1;  ///< for the default budget (runTune: the number of scenarios)
  double xtol = 1e-3;      ///< the simplex is converged below this size (unit coordinates)
  int threads = 0;         ///< <= 0: all cores
  std::optional<std::vector<double>> x0;  ///< evaluated first (the start set), when given
  std::function<bool()> cancel{};
  std::function<void(long cost_done, long cost_budget, const TuneEval& best)> progress{};
};

struct SearchResult {
  TuneEval best;       ///< the best feasible evaluation (first of equals); infeasible if none
  TuneEval best_grid;  ///< the best grid point
  std::optional<TuneEval> start;  ///< x0's evaluation
  /// x0, the grid in order, then each start's steps in order (without per_scenario)
  std::vector<TuneEval> history;
  std::vector<bool> flat;  ///< per axis: no grid line along it changed the objective
  int grid_per_axis = 0;
  long grid_cost = 0, cost = 0, budget = 0;
  bool cancelled = false;
};

/// The grid points per axis when not given: 21, 9, 5, 4, 3, 3 for 1..6 axes.
int defaultGridPerAxis(std::size_t axes);
/// The coarse grid, then Nelder-Mead (in unit coordinates) from the best few grid points,
/// deterministic whatever the threads (docs/tuning.md, "The tuner"). Points outside the box are
/// infeasible and cost nothing. Throws ParamError ("grid") for a grid beyond kMaxGridPoints.
SearchResult minimize(const std::vector<SearchAxis>& box, const SearchFunction& f,
                      const SearchOptions& o = {});

}  // namespace fivebar::tune
