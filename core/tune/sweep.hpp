#pragma once
// Parameter sweeps (issue #18): a 1-D or 2-D grid over any numeric schema field, each point run
// in one or more modes, with the metrics of `fivebar run --metrics`, the divergence, the
// harmonic-balance verdict of the point (eq. 16) and, on request, the largest speed factor the
// mode survives (the overload map). The points run on a thread pool; a row is bit-identical to
// `fivebar run` with the same set (the same Simulation, metrics only, no trace).
//
// Layer: core/tune sits above io (it reads and writes sweep files through io's bounded reader
// and AtomicFile).

#include <atomic>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/io/atomic_file.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/metrics.hpp"

namespace fivebar::tune {

/// One varied field: PATH=LO:HI:N[:log] (`--vary`). n >= 1 values from lo to hi inclusive,
/// evenly spaced, or geometrically (log: lo, hi > 0). The path is any Number field or pair
/// element of the schema ("anti_windup.T2", "saturation.u_max[0]", "scenario.speed_factor").
struct SweepAxis {
  std::string path;
  double lo = 0, hi = 0;
  int n = 1;
  bool log = false;
  /// The n values; values()[i] is exactly what a point sets (the CSV prints it round-trip).
  std::vector<double> values() const;
};

/// Parses "PATH=LO:HI:N[:log]"; throws ParamError naming `option`, the bound and the value:
/// an unknown or non-numeric path (named), a bound outside the field's schema bounds, n outside
/// [1, kMaxAxisPoints], lo > hi, log with lo <= 0.
SweepAxis parseSweepAxis(const std::string& spec, const std::string& option = "--vary");
inline constexpr int kMaxAxisPoints = 1000;
/// The most points of a grid (all axes), times the modes: refused beyond (ParamError "--vary").
inline constexpr std::size_t kMaxSweepRuns = 1000000;
/// The most shards a sweep is split into (`--shard K/N`, N <= kMaxShards; also when read).
inline constexpr int kMaxShards = 100000;

/// The harmonic-balance verdict of a set and mode (eq. 16, the describing function of eq. 15):
/// whether a limit cycle is predicted, and the one that bounds the region of attraction (the
/// unstable intersection of smallest amplitude): its frequency and amplitude u^/u_max.
struct LimitCycleVerdict {
  bool applicable = true;  ///< false: no LTI loop around the saturation (clamping)
  bool limit_cycle = false;
  double w = std::numeric_limits<double>::quiet_NaN();         ///< rad/s
  double uhat_rel = std::numeric_limits<double>::quiet_NaN();  ///< u^/u_max
  /// The closest approach of -L_v(jw) to the -1/N ray (analysis::Verdict::margin; 0 when they
  /// intersect): how far the point is from a predicted limit cycle.
  double margin = std::numeric_limits<double>::quiet_NaN();
};

/// What one run of a point gives.
struct PointResult {
  Metrics metrics;  ///< as `fivebar run --metrics` (diverged, reason, t_diverged included)
  long samples = 0;
  LimitCycleVerdict verdict;
  /// The largest scenario.speed_factor the mode survives without diverging (SweepMetric::
  /// MaxOverload only; NaN otherwise).
  double max_overload = std::numeric_limits<double>::quiet_NaN();
};

enum class SweepMetric { Run, MaxOverload };

/// Bisection of the overload map: the largest speed factor in [lo, hi] that does not diverge,
/// to a relative tolerance.
struct OverloadSearch {
  double lo = 0.25, hi = 4.0, rel_tol = 0.01;
};

/// Options of a point's evaluation.
struct EvalOptions {
  std::optional<AwMode> mode;      ///< unset: the set's own
  std::optional<PlantType> plant;  ///< unset: the set's own
  bool verdict = true;             ///< compute the harmonic-balance verdict
  SweepMetric metric = SweepMetric::Run;
  OverloadSearch overload;
  /// Polled every 256 samples of a run: true stops the run (the result is then not used).
  std::function<bool()> cancel{};
};

/// Runs the set p (validated; scenario already inlined, as withScenarioInlined gives) once in
/// one mode: the same Simulation as `fivebar run` (metrics only), plus the verdict, plus the
/// overload bisection when asked. Throws ParamError for an invalid set. Thread-safe.
PointResult evaluateSet(const ParamSet& p, const EvalOptions& o = {});

/// A sweep: the base set (scenario inlined), the axes (1 or 2), the modes, the plant.
struct SweepSpec {
  ParamSet base;
  std::vector<SweepAxis> axes;
  std::vector<AwMode> modes;       ///< empty: the base set's mode
  std::optional<PlantType> plant;  ///< unset: the base set's
  bool verdict = true;
  SweepMetric metric = SweepMetric::Run;
  OverloadSearch overload;
  int shard_k = 0, shard_n = 1;  ///< run only grid points with index % shard_n == shard_k
};

/// One row: a grid point in one mode.
struct SweepRow {
  std::size_t index = 0;       ///< the grid point's index (first axis outermost)
  std::vector<double> values;  ///< one per axis
  AwMode mode = AwMode::Awca;
  PointResult result;
};

struct SweepResult {
  std::vector<std::string> paths;  ///< the axes' paths (the CSV's first columns)
  std::vector<SweepRow> rows;      ///< in grid order, then mode order (deterministic)
  std::size_t points = 0;          ///< grid points (all shards)
  std::size_t skipped = 0;         ///< points refused by a cross-field bound (T2 < T1), counted
  std::vector<std::string> skipped_why;  ///< the first few reasons, as validate says them
  std::string definition_hash;           ///< sweepHash(spec) (shards must agree)
  int shard_k = 0, shard_n = 1;
  bool cancelled = false;  ///< stopped by the cancel callback; rows holds the points done
  bool verdict = true;     ///< the verdict columns were computed (else empty)
  SweepMetric metric = SweepMetric::Run;  ///< MaxOverload: the max_overload column
};
/// skipped_why keeps the first this many reasons (in grid order, "point 17: <reason>").
inline constexpr std::size_t kMaxSkippedWhy = 5;
/// The largest sweep file readSweepFile reads: kMaxSweepRuns rows of about 500 bytes.
inline constexpr std::size_t kMaxSweepFileBytes = std::size_t{1} << 30;

struct SweepCallbacks {
  /// After each finished run (any thread, serialized): runs done, runs in all.
  std::function<void(std::size_t done, std::size_t total)> progress{};
  /// Polled often (within a run, every 256 samples): true stops the sweep soon.
  std::function<bool()> cancel{};
};

/// The set at a grid point: base with each axis' path set to its value, validated. Throws
/// ParamError (the cross-field bound's message) when the point is out of bounds.
ParamSet pointParams(const SweepSpec& s, const std::vector<double>& values);

/// Runs the sweep (threads <= 0: all cores). Rows in grid order whatever the threads.
SweepResult runSweep(const SweepSpec& s, const SweepCallbacks& cb = {}, int threads = 0);

/// A hash of the sweep's definition (axes, modes, plant, metric, options) and the base set's
/// paramsHash; the shard numbers are not part of it.
std::string sweepHash(const SweepSpec& s);

/// The sweep as CSV (the columns of docs/tuning.md) and as JSON; read back by readSweepFile.
std::string sweepCsv(const SweepResult& r);
nlohmann::json sweepJson(const SweepResult& r);
/// Reads a sweep file written by sweepCsv/sweepJson (bounded reader; ParamError naming the
/// file and line for anything else).
SweepResult readSweepFile(const std::string& path);
/// Joins shards of one sweep into one result, rows in grid order; refuses (ParamError) shards
/// of different definitions, duplicate or missing shards.
SweepResult mergeSweeps(const std::vector<SweepResult>& shards);

/// The CSV's columns, in order: point (the grid index), the paths, mode, the metrics of
/// `fivebar run --metrics` (d_max ... t_sat), samples, diverged, reason, t_diverged,
/// limit_cycle, lc_w, lc_uhat_rel, lc_margin, and max_overload when r.metric is MaxOverload.
std::vector<std::string> sweepColumns(const SweepResult& r);
/// True when a sweep file of this name is JSON (it ends in ".json"); else it is CSV.
bool isJsonSweepPath(const std::string& path);
/// Writes r into an open AtomicFile (opened, and so checked, before the sweep ran) and commits
/// it: JSON when its path ends in ".json" (sweepJson's content, one row a line), else CSV
/// (sweepCsv's bytes). The rows are formatted one at a time into the file's buffer (the text is
/// never held whole in memory).
void writeSweepFile(AtomicFile& out, const SweepResult& r);

}  // namespace fivebar::tune
