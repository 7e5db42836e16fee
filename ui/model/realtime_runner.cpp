#include "ui/model/realtime_runner.h"

#include <algorithm>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"

namespace fivebar::ui {

RealtimeRunner::RealtimeRunner(QObject* parent) : QObject(parent) {
  timer_.setTimerType(Qt::PreciseTimer);
  timer_.setInterval(kFrameIntervalMs);
  connect(&timer_, &QTimer::timeout, this, &RealtimeRunner::tick);
}

RealtimeRunner::~RealtimeRunner() = default;

void RealtimeRunner::configure(const ParamSet& p, const std::vector<std::string>& modes) {
  timer_.stop();
  params_ = p;
  modes_ = modes;
  lanes_.clear();
  for (const auto& m : modes) {
    Lane lane;
    lane.mode = m;
    try {
      lane.sim = std::make_unique<Simulation>(withScenarioInlined(p), parseEnum<AwMode>(m, "mode"));
    } catch (const std::exception& e) {
      lane.error = e.what();
    }
    lanes_.push_back(std::move(lane));
  }
  target_ = 0;
  rtf_ = fps_ = 0;
  emit lanesReset();
  emit stateChanged();
  emit frame();
}

void RealtimeRunner::reset() {
  configure(params_, modes_);
}

void RealtimeRunner::setSpeed(double speed) {
  speed_ = std::max(0.0, speed);
  emit stateChanged();
}

bool RealtimeRunner::finished() const {
  for (const auto& l : lanes_)
    if (l.sim && !l.sim->done()) return false;
  return true;
}

double RealtimeRunner::simTime() const {
  double t = 0;
  for (const auto& l : lanes_)
    if (l.sim) t = std::max(t, l.sim->time());
  return t;
}

double RealtimeRunner::endTime() const {
  double t = 0;
  for (const auto& l : lanes_)
    if (l.sim) t = std::max(t, l.sim->endTime());
  return t;
}

double RealtimeRunner::clock() const {
  return std::min(simTime(), endTime());
}

void RealtimeRunner::play() {
  if (lanes_.empty() || finished()) return;
  target_ = simTime();
  wall_.start();
  window_.start();
  windowSim0_ = target_;
  windowFrames_ = 0;
  timer_.start();
  emit stateChanged();
}

void RealtimeRunner::pause() {
  timer_.stop();
  emit stateChanged();
}

void RealtimeRunner::stepOnce() {
  timer_.stop();
  for (auto& l : lanes_)
    if (l.sim) l.sim->step();
  target_ = simTime();
  emit frame();
  emit stateChanged();
  if (finished()) emit runFinished();
}

void RealtimeRunner::advanceTo(double t, const QElapsedTimer& budget) {
  // Lanes alternate in chunks so that an exhausted budget leaves them at about the same time.
  constexpr int kChunk = 64;
  for (bool any = true; any;) {
    any = false;
    for (auto& l : lanes_) {
      if (!l.sim || l.sim->done()) continue;
      for (int k = 0; k < kChunk && l.sim->time() < t; ++k)
        if (!l.sim->step()) break;
      if (!l.sim->done() && l.sim->time() < t) any = true;
    }
    if (budget.elapsed() >= kFrameBudgetMs) break;
  }
}

void RealtimeRunner::tick() {
  QElapsedTimer budget;
  budget.start();
  const double dtWall = static_cast<double>(wall_.nsecsElapsed()) * 1e-9;
  wall_.restart();
  if (speed_ > 0) {
    // Never let the target run away when the machine is too slow: at most one frame behind.
    const double now = simTime();
    target_ = std::min(target_ + speed_ * dtWall, now + speed_ * 2 * kFrameIntervalMs * 1e-3);
  } else {
    target_ = endTime();
  }
  advanceTo(target_, budget);
  ++windowFrames_;
  const double windowS = static_cast<double>(window_.nsecsElapsed()) * 1e-9;
  if (windowS >= 0.5) {
    rtf_ = (simTime() - windowSim0_) / windowS;
    fps_ = windowFrames_ / windowS;
    window_.restart();
    windowSim0_ = simTime();
    windowFrames_ = 0;
  }
  // At the end the timer stops first: the last frame is drawn as a paused one (in full).
  const bool over = finished();
  if (over) timer_.stop();
  emit frame();
  if (over) {
    emit stateChanged();
    emit runFinished();
  }
}

}  // namespace fivebar::ui
