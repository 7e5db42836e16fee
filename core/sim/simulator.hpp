#pragma once
// The closed loop: reference -> controller (eq. 9-25) -> plant, sampled at Ts with the
// command held; the trace (one row per sample) and the metrics of section V.
// A run that diverges (NaN, position error beyond simulation.diverge_error, leaving the
// workspace or a singularity margin) stops and is reported as diverged at time t.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "core/control/controller.hpp"
#include "core/control/trajectory.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/metrics.hpp"
#include "core/sim/plant.hpp"
#include "core/sim/trace.hpp"

namespace fivebar {

/// A closed-loop simulation that can be stepped (the studio's real-time mode) or run whole.
class Simulation {
 public:
  /// Validates p, checks the scenario against the workspace (throws ParamError naming the
  /// segment), builds controller and plant. mode/plant unset: those of p. The scenario must be
  /// read already (a scenario.file is inlined by io's resolveScenarioFile).
  /// check_scenario = false skips the workspace check (for runs of a set already checked).
  explicit Simulation(const ParamSet& p, std::optional<AwMode> mode = {},
                      std::optional<PlantType> plant = {}, bool check_scenario = true);
  ~Simulation();
  /// One controller sample. Returns false when the run is over (done or diverged).
  bool step();
  /// Runs to the end; `cancel` (if given) is polled every 256 samples.
  void run(const std::function<bool()>& cancel = {});
  bool done() const { return done_; }
  bool diverged() const { return diverged_; }
  double time() const { return n_ * Ts_; }
  double endTime() const { return tEnd_; }
  const Trace& trace() const { return trace_; }
  /// Moves the trace out without a copy (simulate() hands a finished run's trace over this way);
  /// trace() is empty afterwards.
  Trace takeTrace() { return std::move(trace_); }
  const Trajectory& trajectory() const { return traj_; }
  const Controller& controller() const { return *ctrl_; }
  const Plant& plant() const { return *plant_; }
  const ParamSet& params() const { return p_; }
  AwMode mode() const { return mode_; }
  /// Metrics of what has run so far (diverged runs carry only the time and the reason).
  Metrics metrics() const;
  const std::string& divergeReason() const { return reason_; }

 private:
  void fail(const std::string& why);
  ParamSet p_;
  AwMode mode_;
  Trajectory traj_;
  std::unique_ptr<Controller> ctrl_;
  std::unique_ptr<Plant> plant_;
  const Kinematics* sharedKin_ = nullptr;  // the plant's, when it has the controller's geometry
  Trace trace_;
  double Ts_ = 0, tEnd_ = 0;
  long n_ = 0, nEnd_ = 0;
  bool done_ = false, diverged_ = false;
  double tDiverged_ = 0;
  std::string reason_;
};

struct RunResult {
  AwMode mode = AwMode::Awca;
  PlantType plant = PlantType::Model;
  Trace trace;
  Metrics metrics;
};

/// Runs one mode whole.
RunResult simulate(const ParamSet& p, std::optional<AwMode> mode = {},
                   std::optional<PlantType> plant = {}, bool check_scenario = true);
/// Runs several modes, in parallel on the machine's cores (std::thread).
std::vector<RunResult> simulateModes(const ParamSet& p, const std::vector<AwMode>& modes,
                                     std::optional<PlantType> plant = {}, int threads = 0);

}  // namespace fivebar
