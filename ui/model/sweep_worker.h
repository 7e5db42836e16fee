#pragma once
// The studio's sweeps (issue #18): one tune::runSweep at a time on a thread of its own, so the
// GUI thread never waits. Progress comes back as queued signals (at most one in the event queue
// at a time); Cancel sets an atomic flag that runSweep polls inside each run (every 256
// samples), so a sweep stops within a fraction of one run and keeps the points done.
//
// Also the model side of the Sweep panel: the value of a metric in display units, and the
// detection of flat directions (a swept parameter that changes no metric, deliverable 6).

#include <QMetaType>
#include <QObject>
#include <QPointer>
#include <QString>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "core/tune/sweep.hpp"

class QThread;

namespace fivebar::ui {

/// The metric a sweep shows besides the Section V ones: the overload map's largest speed
/// factor (SweepMetric::MaxOverload).
inline constexpr const char* kMaxOverload = "max_overload";

/// A finished (or cancelled) sweep with what it was asked for: kept in memory with the study.
struct SweepRun {
  tune::SweepSpec spec;  ///< base: the document's set with its scenario inlined
  std::string metric;    ///< a metricNames() name or kMaxOverload
  tune::SweepResult result;
  std::string baseHash;  ///< paramsHash of the document's set the sweep was made of
  double elapsedMs = 0;
  QString label;  ///< how the results list names it
};
using SweepRunPtr = std::shared_ptr<const SweepRun>;

/// The axis PATH=LO:HI:N[:log] as `fivebar sweep --vary` takes it (tune::parseSweepAxis):
/// throws ParamError naming the path, the bound and the value.
tune::SweepAxis makeSweepAxis(const std::string& path, double lo, double hi, int n, bool log);

/// The metrics a sweep can show: metricNames() and kMaxOverload.
const std::vector<std::string>& sweepMetrics();
/// Display units: lengths in mm, areas in mm^2 (metricUnit), the speed factor as a factor.
double metricDisplayScale(const std::string& metric);
QString metricDisplayUnit(const std::string& metric);
QString metricDisplayLabel(const std::string& metric);
/// "Delta_A [mm^2]".
QString metricAxisTitle(const std::string& metric);
/// The value of `metric` for a row in display units; NaN when the row diverged (a Section V
/// metric of a diverged run is no result) or the value is undefined (cycle time not reached).
double sweepMetricValue(const tune::SweepRow& row, const std::string& metric);

/// The relative tolerance of a flat direction. Not 1e-12: T1 cancels from the path only
/// algebraically (eq. 14), and the run's arithmetic differs by up to a few 1e-9 relative across
/// a T1 sweep (Delta_A of the first 0.25 s of the paper scenario at u_max = 5 m/s^2:
/// 6.8458588253e-10 at T1 = 4 ms against 6.8458588128e-10 at 40 ms); a parameter that shapes the
/// path changes a metric by far more than 1e-7 over a grid.
inline constexpr double kFlatTolerance = 1e-7;

/// Per axis of r: true when the axis changes no metric of the path across the sweep, i.e. along
/// that axis (every other axis held) all finite values of every metric of metricNames() but
/// |delta|_max, the divergence and, when computed, max_overload are equal to within a relative
/// kFlatTolerance. |delta|_max = |u - v|_max is left out: it is the size of the anti-windup's
/// own signal, not of the path, and T1 scales it by construction (eq. 17, ||H_delta||_1 = T1). An
/// axis with fewer than two rows along it is not called flat.
std::vector<bool> flatAxes(const tune::SweepResult& r);
/// Why a parameter can be a flat direction (the tooltip of the picker and the plot's label).
QString flatDirectionWhy(const std::string& path);

class SweepWorker : public QObject {
  Q_OBJECT

 public:
  explicit SweepWorker(QObject* parent = nullptr);
  /// Cancels a running sweep and waits for its thread.
  ~SweepWorker() override;

  /// Starts the sweep; false (nothing started) while another one runs. threads <= 0: all cores.
  bool start(tune::SweepSpec spec, std::string metric, std::string baseHash, QString label,
             int threads = 0);
  /// Asks the running sweep to stop; finished() follows with the points done.
  void cancel();
  bool busy() const { return busy_.load(); }
  /// Blocks until no sweep runs (tests and shutdown only); false after timeoutMs.
  bool waitForIdle(int timeoutMs);

 signals:
  /// Runs done of all (on the GUI thread; coalesced).
  void progress(qulonglong done, qulonglong total);
  /// The sweep ended, done or cancelled (result.cancelled), or failed (error() non-empty).
  void finished(fivebar::ui::SweepRunPtr run);
  /// The sweep could not run (a ParamError of the spec): the message.
  void failed(QString message);

 private:
  QPointer<QThread> thread_;
  std::atomic<bool> cancel_{false};
  std::atomic<bool> busy_{false};
  std::atomic<bool> progressPending_{false};
  std::atomic<unsigned long long> done_{0}, total_{0};
};

}  // namespace fivebar::ui

Q_DECLARE_METATYPE(fivebar::ui::SweepRunPtr)
