#pragma once
// The closed loop: reference -> controller (eq. 9-25) -> plant, sampled at Ts with the
// command held; the trace (one row per sample) and the metrics of section V.
// A run that diverges (NaN, position error beyond simulation.diverge_error, leaving the
// workspace or a singularity margin) stops and is reported as diverged at time t.
// A run's memory is bounded: the metrics are accumulated as it goes (MetricsAccumulator), the
// rows go to a sink as they are produced, and the whole trace is kept only when asked for
// (RunOptions::keep_trace). A run's length is bounded before it starts (kMaxRunSamples).

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "core/control/controller.hpp"
#include "core/control/governor.hpp"
#include "core/control/trajectory.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/metrics.hpp"
#include "core/sim/plant.hpp"
#include "core/sim/trace.hpp"

namespace fivebar {

/// The most samples a run may have, t_end / Ts (with t_end = 0 the scenario's duration): an
/// hour at 4 kHz (14.4 M) fits, an hour at Ts = 1 us (3.6 G) is refused before the run starts
/// (ParamError naming simulation.t_end and controller.Ts). docs/parameters.md, "simulation".
inline constexpr double kMaxRunSamples = 20e6;

/// Throws ParamError when t_end / Ts exceeds kMaxRunSamples (t_end: the run's length in s).
void checkSampleCount(double Ts, double t_end, bool t_end_from_scenario = false);

/// What a run keeps and where its rows go.
struct RunOptions {
  /// Keep every row in memory (Simulation::trace(), RunResult::trace): the studio, the tests,
  /// the analysis. false: only the metrics, in memory bounded whatever the run's length.
  bool keep_trace = true;
  /// Each row as it is produced (a streamed trace file); called on the run's thread.
  std::function<void(const Trace::Row&)> row_sink{};
};

/// A closed-loop simulation that can be stepped (the studio's real-time mode) or run whole.
class Simulation {
 public:
  /// Validates p, checks the scenario against the workspace (throws ParamError naming the
  /// segment), builds controller and plant. mode/plant unset: those of p. The scenario must be
  /// read already (a scenario.file is inlined by io's resolveScenarioFile).
  /// check_scenario = false skips the workspace check (for runs of a set already checked).
  /// A run longer than kMaxRunSamples is refused before anything else is built.
  explicit Simulation(const ParamSet& p, std::optional<AwMode> mode = {},
                      std::optional<PlantType> plant = {}, bool check_scenario = true,
                      RunOptions options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;
  /// One controller sample. Returns false when the run is over (done or diverged).
  bool step();
  /// Runs to the end; `cancel` (if given) is polled every 256 samples.
  void run(const std::function<bool()>& cancel = {});
  bool done() const { return done_; }
  bool diverged() const { return diverged_; }
  double time() const { return n_ * Ts_; }
  double endTime() const { return tEnd_; }
  /// The rows so far (empty unless RunOptions::keep_trace).
  const Trace& trace() const { return trace_; }
  /// The number of rows produced so far (kept or not).
  long samples() const { return metrics_->rows(); }
  /// Moves the trace out without a copy (simulate() hands a finished run's trace over this way);
  /// trace() is empty afterwards.
  Trace takeTrace() { return std::move(trace_); }
  const Trajectory& trajectory() const { return traj_; }
  /// The path-speed governor (governor.enabled), or nullptr.
  const Governor* governor() const { return gov_.get(); }
  const Controller& controller() const { return *ctrl_; }
  const Plant& plant() const { return *plant_; }
  const ParamSet& params() const { return p_; }
  AwMode mode() const { return mode_; }
  /// Metrics of what has run so far (diverged runs carry only the time and the reason),
  /// accumulated sample by sample: equal to computeMetrics(trace()) bit for bit.
  Metrics metrics() const;
  const std::string& divergeReason() const { return reason_; }

 private:
  void fail(const std::string& why);
  ParamSet p_;
  AwMode mode_;
  Trajectory traj_;
  std::unique_ptr<Controller> ctrl_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<Governor> gov_;          // on traj_: Simulation does not move
  const Kinematics* sharedKin_ = nullptr;  // the plant's, when it has the controller's geometry
  RunOptions options_;
  std::size_t cursor_ = 0;  // the trajectory's segment at the last sample
  Trace trace_;
  std::optional<MetricsAccumulator> metrics_;  // on traj_: Simulation does not move
  double Ts_ = 0, tEnd_ = 0;
  long n_ = 0, nEnd_ = 0;
  long nMax_ = 0;             // governed: the most samples (the duration / governor.sdot_min)
  bool governedEnd_ = false;  // governed with t_end = 0: the run ends when tau passes the end
  bool done_ = false, diverged_ = false;
  double tDiverged_ = 0;
  std::string reason_;
};

struct RunResult {
  AwMode mode = AwMode::Awca;
  PlantType plant = PlantType::Model;
  Trace trace;  ///< empty unless RunOptions::keep_trace
  Metrics metrics;
  long samples = 0;  ///< rows produced
};

/// Runs one mode whole.
RunResult simulate(const ParamSet& p, std::optional<AwMode> mode = {},
                   std::optional<PlantType> plant = {}, bool check_scenario = true,
                   const RunOptions& options = {});
/// Runs several modes, in parallel on the machine's cores (std::thread); keep_trace as
/// RunOptions::keep_trace.
std::vector<RunResult> simulateModes(const ParamSet& p, const std::vector<AwMode>& modes,
                                     std::optional<PlantType> plant = {}, int threads = 0,
                                     bool keep_trace = true);

}  // namespace fivebar
