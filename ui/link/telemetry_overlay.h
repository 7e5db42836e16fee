#pragma once
// The controller's run as a trace the plots can draw beside the local simulation: the
// telemetry rows from the cycle of START to the end of the run, on the scenario's own time
// axis (the approach that the controller drives first, when the robot did not stand at the
// scenario's start, is cut off: t = 0 is the scenario's start, as in the local simulation).
// When the run ends, the paper's benchmarks are computed from it (computeMetrics) so that the
// comparison plot shows the controller beside the simulated modes.

#include <QObject>
#include <deque>
#include <memory>
#include <optional>

#include "core/control/trajectory.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/metrics.hpp"
#include "core/sim/trace.hpp"
#include "ui/link/controller_link.h"

class QTimer;

namespace fivebar::ui {

class TelemetryOverlay : public QObject {
  Q_OBJECT

 public:
  explicit TelemetryOverlay(ControllerLink* link, QObject* parent = nullptr);

  /// The trace of the current or last run (null before the first). It grows while the run
  /// lasts; a new run replaces it (the old one stays alive for whoever holds it).
  std::shared_ptr<const Trace> trace() const { return trace_; }
  bool active() const { return active_; }
  bool finished() const { return trace_ && !active_; }
  const Metrics& metrics() const { return metrics_; }
  /// The set the controller ran (what the studio read back), if known.
  const std::optional<ParamSet>& params() const { return params_; }
  /// Duration of the approach cut off (s).
  double approachDuration() const { return approach_; }
  /// Number of runs seen.
  int runs() const { return runs_; }
  /// Why the finished run is not a whole run ("stopped (commanded)", "cut off (link lost)"),
  /// empty for a run that ended by itself (run_complete) or by a fault.
  const QString& incomplete() const { return incomplete_; }
  /// A doubt about the time axis, empty if none.
  const QString& note() const { return note_; }
  /// The most rows a run keeps (beyond: the overlay stops growing and says so).
  static constexpr size_t kMaxRows = 600'000;  // 150 s at 4 kHz, 10 min at 1 kHz (~140 MB)
  static constexpr size_t kRecentMax = 8192;

 signals:
  /// A run started: trace() is new (and empty or nearly so).
  void runStarted();
  /// Rows were appended to trace().
  void rowsAppended();
  /// The run ended: metrics() are final.
  void runFinished();

 private:
  void onState();
  void onRows();
  void append(const TelemetrySample& s);
  void resolveStart(const TelemetrySample& first);
  void finish();

  ControllerLink* link_;
  std::shared_ptr<Trace> trace_;
  std::optional<Trajectory> trajectory_;  // the scenario's own trajectory (metrics)
  std::optional<ParamSet> params_;
  Metrics metrics_;
  double approach_ = 0;
  double Ts_ = 0;
  std::uint64_t startCycle_ = 0;       ///< the run's first cycle on its path
  std::uint64_t startStateCycle_ = 0;  ///< the cycle of its START (STATE running)
  std::optional<std::uint64_t> endCycle_;
  bool active_ = false;
  bool faulted_ = false;
  bool startPending_ = false;
  std::optional<TelemetrySample> before_;  // the newest row before START
  std::optional<link::StateReason> endReason_;
  QString incomplete_, note_;
  int runs_ = 0;
  std::deque<TelemetrySample> recent_;  // the last 0.5 s: rows that came before the STATE
  QTimer* finishTimer_ = nullptr;       // rows after the end may never come (unsubscribed)
};

}  // namespace fivebar::ui
