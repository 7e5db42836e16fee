#include "ui/model/simulation_worker.h"

#include <QElapsedTimer>
#include <QThread>
#include <array>
#include <cmath>
#include <functional>
#include <mutex>
#include <optional>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"
#include "core/sim/simulator.hpp"
#include "ui/model/trace_decimator.h"

namespace fivebar::ui {
namespace {

/// The samples of a run of `p`: t_end (or the scenario's duration) / Ts, and the first.
long runSamples(const ParamSet& p) {
  const double tEnd =
      p.simulation.t_end > 0 ? p.simulation.t_end : Trajectory::fromScenario(p.scenario).duration();
  return static_cast<long>(std::floor(tEnd / p.controller.Ts + 1e-9)) + 1;
}

/// A long run of `mode`, decimated for drawing (TraceDecimator); false when cancelled. The run
/// streams (RunOptions: no trace kept, every row to a sink, the metrics accumulated as it runs):
/// the rows go straight into the decimator, so neither the worker nor the plots ever hold the
/// whole trace.
bool runDecimated(const ParamSet& p, AwMode mode, const std::function<bool()>& cancel,
                  ModeRun& run) {
  std::optional<TraceDecimator> dec;
  std::array<long, 2> saturatedRows{0, 0};
  const auto take = [&](const Trace::Row& r) {
    // As axisSaturationTime counts them.
    if (std::abs(r[kUx]) > r[kUmaxX]) ++saturatedRows[0];
    if (std::abs(r[kUy]) > r[kUmaxY]) ++saturatedRows[1];
    dec->add(r);
  };
  RunOptions o;
  o.keep_trace = false;
  o.row_sink = take;
  Simulation sim(p, mode, {}, true, std::move(o));
  dec.emplace(0.0, sim.endTime());
  sim.run(cancel);
  if (!sim.done()) return false;
  run.metrics = sim.metrics();
  const double Ts = p.controller.Ts;
  run.samples = dec->rowsSeen();
  run.axisSaturation = {static_cast<double>(saturatedRows[0]) * Ts,
                        static_cast<double>(saturatedRows[1]) * Ts};
  run.decimated = true;
  run.trace = std::make_shared<const Trace>(dec->finish());
  return true;
}

}  // namespace

struct SimulationWorker::Job {
  unsigned long long gen = 0;
  SimulationWorker::Options options;
  std::shared_ptr<StudyResult> result;
  std::atomic<int> remaining{0};
  std::atomic<bool> cancelled{false};
  QElapsedTimer clock;
};

SimulationWorker::SimulationWorker(QObject* parent) : QObject(parent) {
  qRegisterMetaType<StudyPtr>("fivebar::ui::StudyPtr");
  pool_.setMaxThreadCount(std::max(2, QThread::idealThreadCount()));
  pool_.setExpiryTimeout(-1);
}

SimulationWorker::~SimulationWorker() {
  cancel();
  pool_.waitForDone();
}

bool SimulationWorker::outdated(const Job& job) const {
  return job.gen != gen_.load();
}

void SimulationWorker::cancel() {
  pending_.reset();
  inFlight_ = 0;
  ++gen_;
}

void SimulationWorker::waitForIdle() {
  pool_.waitForDone();
}

bool SimulationWorker::waitForIdle(int timeoutMs) {
  return pool_.waitForDone(timeoutMs);
}

unsigned long long SimulationWorker::submit(const ParamSet& p,
                                            const std::vector<std::string>& modes,
                                            const Options& options) {
  const bool wait = options.coalesce && !modes.empty() && inFlight_ != 0 &&
                    inFlight_ == gen_.load() && lastStudyMs_ <= kCoalesceMs &&
                    static_cast<double>(inFlightClock_.elapsed()) <= kCoalesceMs;
  if (wait) {
    pending_ = std::make_unique<Pending>(Pending{p, modes, options});
    return gen_.load() + 1;
  }
  pending_.reset();
  return start(p, modes, options);
}

void SimulationWorker::jobEnded(unsigned long long generation) {
  if (generation != inFlight_) return;
  inFlight_ = 0;
  if (!pending_) return;
  const std::unique_ptr<Pending> next = std::move(pending_);
  start(next->params, next->modes, next->options);
}

unsigned long long SimulationWorker::start(const ParamSet& p, const std::vector<std::string>& modes,
                                           const Options& options) {
  auto job = std::make_shared<Job>();
  job->gen = ++gen_;
  job->options = options;
  if (job->options.analysisModes.empty()) job->options.analysisModes = modes;
  job->clock.start();
  job->result = std::make_shared<StudyResult>();
  job->result->generation = job->gen;
  // A scenario file is read here, once, and its segments inlined (the core's algorithms take a
  // scenario already read); a file that cannot be read fails the study with the file's error.
  try {
    job->result->params = withScenarioInlined(p);
  } catch (const ParamError& e) {
    job->result->params = p;
    job->result->error = e.what();
    job->result->errorField = e.field();
  }
  job->result->runs.resize(modes.size());
  for (size_t i = 0; i < modes.size(); ++i) {
    job->result->runs[i].mode = modes[i];
    job->result->runs[i].trace = std::make_shared<const Trace>();
  }
  const bool analyze = options.analyze && !job->options.analysisModes.empty();
  job->remaining = static_cast<int>(modes.size()) + 1 + (analyze ? 1 : 0);
  active_ += job->remaining.load();
  if (!modes.empty()) {
    inFlight_ = job->gen;
    inFlightClock_.start();
  } else {
    inFlight_ = 0;
  }
  emit started(job->gen);
  pool_.start([this, job] { runGeometry(job); });
  if (analyze) pool_.start([this, job] { runAnalysis(job); });
  for (size_t i = 0; i < modes.size(); ++i) pool_.start([this, job, i] { runMode(job, i); });
  return job->gen;
}

void SimulationWorker::runGeometry(const std::shared_ptr<Job>& job) {
  StudyResult& r = *job->result;
  if (!outdated(*job)) {
    r.boundary = workspaceBoundary(r.params.robot);
    if (r.error.empty()) try {
        r.trajectory = trajectoryOf(r.params.scenario);
      } catch (const ParamError& e) {
        r.error = e.what();
        r.errorField = e.field();
      } catch (const std::exception& e) {
        r.error = e.what();
      }
  }
  taskDone(job);
}

std::shared_ptr<const Trajectory> SimulationWorker::trajectoryOf(const ScenarioParams& s) {
  {
    const std::lock_guard<std::mutex> lock(geometryMutex_);
    if (geometryScenario_ && *geometryScenario_ == s) return geometryTrajectory_;
  }
  auto traj = std::make_shared<const Trajectory>(Trajectory::fromScenario(s));
  const std::lock_guard<std::mutex> lock(geometryMutex_);
  geometryScenario_ = s;
  geometryTrajectory_ = traj;
  return traj;
}

void SimulationWorker::runAnalysis(const std::shared_ptr<Job>& job) {
  StudyResult& r = *job->result;
  if (!outdated(*job)) {
    QElapsedTimer clock;
    clock.start();
    try {
      analysis::AnalysisOptions o;
      o.modes.clear();  // the modes asked for, not after the defaults (each was analyzed twice)
      for (const std::string& m : job->options.analysisModes)
        o.modes.push_back(parseEnum<AwMode>(m, "mode"));
      o.sampled = job->options.sampledLoci;
      // Gamma of eq. (18) from the direction of the last (the overloaded) part of the scenario.
      const Trajectory traj = Trajectory::fromScenario(r.params.scenario);
      if (traj.parts() > 0) {
        const auto& seg = traj.partPath(traj.parts() - 1);
        const Vec2 d = seg.p1 - seg.p0;
        if (d.norm() > 1e-9) o.direction = d;
      }
      r.analysis = std::make_shared<const analysis::AnalysisResult>(analysis::analyze(r.params, o));
    } catch (const std::exception& e) {
      r.analysisError = e.what();
    }
    r.analysisMs = static_cast<double>(clock.nsecsElapsed()) * 1e-6;
  }
  taskDone(job);
}

void SimulationWorker::runMode(const std::shared_ptr<Job>& job, size_t i) {
  ModeRun& run = job->result->runs[i];
  if (outdated(*job)) {
    job->cancelled = true;
    taskDone(job);
    return;
  }
  try {
    if (!job->result->error.empty())
      throw ParamError(job->result->errorField, "a readable scenario", job->result->error);
    const ParamSet& p = job->result->params;
    const AwMode mode = parseEnum<AwMode>(run.mode, "mode");
    const auto cancel = [this, &job] { return outdated(*job); };
    if (TraceDecimator::decimates(runSamples(p))) {
      if (!runDecimated(p, mode, cancel, run)) job->cancelled = true;
    } else {
      // A short run: drawn from every sample, as it is.
      Simulation sim(p, mode);
      sim.run(cancel);
      if (!sim.done()) {
        job->cancelled = true;
      } else {
        run.metrics = sim.metrics();  // from the trace: before it is moved out
        run.samples = static_cast<long>(sim.trace().size());
        run.axisSaturation = axisSaturationTime(sim.trace(), p.controller.Ts);
        run.trace = std::make_shared<const Trace>(sim.takeTrace());
      }
    }
  } catch (const ParamError& e) {
    run.error = e.what();
    run.errorField = e.field();
  } catch (const std::exception& e) {
    run.error = e.what();
  }
  taskDone(job);
}

void SimulationWorker::taskDone(const std::shared_ptr<Job>& job) {
  if (--job->remaining == 0) {
    StudyResult& r = *job->result;
    r.cancelled = job->cancelled.load() || outdated(*job);
    r.elapsedMs = static_cast<double>(job->clock.nsecsElapsed()) * 1e-6;
    if (r.error.empty() && !r.runs.empty()) {
      // Every run refused for the same reason: the parameter set itself is at fault.
      bool same = !r.runs.front().error.empty();
      for (const auto& run : r.runs) same = same && run.error == r.runs.front().error;
      if (same) {
        r.error = r.runs.front().error;
        r.errorField = r.runs.front().errorField;
      }
    }
    StudyPtr done = r.cancelled ? nullptr : job->result;
    const unsigned long long gen = job->gen;
    QMetaObject::invokeMethod(
        this,
        [this, done, gen] {
          const bool deliver = done && done->generation == gen_.load();
          if (deliver && !done->runs.empty()) lastStudyMs_ = done->elapsedMs;
          // The waiting request starts before this study is drawn: its runs overlap the drawing.
          jobEnded(gen);
          if (deliver) emit finished(done);
        },
        Qt::QueuedConnection);
  }
  --active_;
}

}  // namespace fivebar::ui
