#pragma once
// Instant runs: every request simulates the whole scenario for each mode on a thread pool
// (one task per mode) and delivers one immutable StudyResult. The newest request wins: a
// generation counter outdates older ones, whose Simulation::run polls it through its cancel
// callback and stops within 256 samples; outdated results are never delivered. The GUI thread
// never waits. A request may instead coalesce (Options::coalesce): a short study still running
// is let finish and shown, the newest coalesced request runs as soon as it ends (while the GUI
// draws it), so that a dragged slider is followed study after study instead of every new
// position outdating the run before it.

#include <QElapsedTimer>
#include <QObject>
#include <QThreadPool>
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/params/param_set.hpp"
#include "ui/model/study.h"

namespace fivebar::ui {

class SimulationWorker : public QObject {
  Q_OBJECT

 public:
  /// The longest study that a coalesced request waits for (ms).
  static constexpr double kCoalesceMs = 100;

  explicit SimulationWorker(QObject* parent = nullptr);
  ~SimulationWorker() override;

  struct Options {
    bool analyze = true;                     ///< also the frequency-domain analysis of the modes
    bool sampledLoci = false;                ///< ... with the sampled loci (z = e^{jwTs})
    std::vector<std::string> analysisModes;  ///< empty: the simulated modes
    /// A study of modes still running that started less than kCoalesceMs ago, when the last
    /// one took at most that long, is not outdated: this request waits for its end (only the
    /// newest waiting request runs). Otherwise (and always when false) it is outdated.
    bool coalesce = false;
  };
  /// Starts a study of `modes` (in this order; may be empty: analysis only) for `p` and
  /// returns its generation. Outdates every earlier request.
  unsigned long long submit(const ParamSet& p, const std::vector<std::string>& modes,
                            const Options& options);
  unsigned long long submit(const ParamSet& p, const std::vector<std::string>& modes) {
    return submit(p, modes, Options{});
  }
  /// Outdates every running request (nothing more is delivered for them).
  void cancel();
  /// The generation of the newest request started (a coalesced one waiting gets the next).
  unsigned long long latest() const { return gen_.load(); }
  /// True while some task of any request still runs.
  bool busy() const { return active_.load() > 0; }
  /// Blocks until every task has ended (tests and shutdown only).
  void waitForIdle();
  /// The same, at most `timeoutMs`; false when some task still runs (work that polls no
  /// cancel, e.g. the check of a huge scenario).
  bool waitForIdle(int timeoutMs);

 signals:
  void started(unsigned long long generation);
  /// The result of the newest request (on the GUI thread).
  void finished(fivebar::ui::StudyPtr result);

 private:
  struct Job;
  void runGeometry(const std::shared_ptr<Job>& job);
  /// The trajectory of `s`: the last one when `s` is the same scenario (it throws ParamError as
  /// Trajectory::fromScenario does).
  std::shared_ptr<const Trajectory> trajectoryOf(const ScenarioParams& s);
  void runAnalysis(const std::shared_ptr<Job>& job);
  void runMode(const std::shared_ptr<Job>& job, size_t i);
  void taskDone(const std::shared_ptr<Job>& job);
  bool outdated(const Job& job) const;
  unsigned long long start(const ParamSet& p, const std::vector<std::string>& modes,
                           const Options& options);
  /// On the GUI thread, after the job of `generation` ended (delivered or not).
  void jobEnded(unsigned long long generation);

  // GUI thread only: the study of modes in flight, its clock, the request waiting for it.
  struct Pending {
    ParamSet params;
    std::vector<std::string> modes;
    Options options;
  };
  unsigned long long inFlight_ = 0;
  QElapsedTimer inFlightClock_;
  double lastStudyMs_ = 0;
  std::unique_ptr<Pending> pending_;

  // The reference trajectory of the last scenario (any thread, under the mutex): a study of
  // the same scenario shares it instead of building it again.
  std::mutex geometryMutex_;
  std::optional<ScenarioParams> geometryScenario_;
  std::shared_ptr<const Trajectory> geometryTrajectory_;

  QThreadPool pool_;
  std::atomic<unsigned long long> gen_{0};
  std::atomic<int> active_{0};
};

}  // namespace fivebar::ui
