#include "ui/link/telemetry_overlay.h"

#include <QTimer>
#include <cmath>
#include <limits>

namespace fivebar::ui {

using link::ControllerState;

TelemetryOverlay::TelemetryOverlay(ControllerLink* link, QObject* parent) : QObject(parent), link_(link) {
  finishTimer_ = new QTimer(this);
  finishTimer_->setSingleShot(true);
  connect(finishTimer_, &QTimer::timeout, this, &TelemetryOverlay::finish);
  connect(link_, &ControllerLink::controllerStateChanged, this, &TelemetryOverlay::onState);
  connect(link_, &ControllerLink::telemetryReceived, this, &TelemetryOverlay::onRows);
  connect(link_, &ControllerLink::statusChanged, this, [this](ControllerLink::Status s) {
    // The run's rows stop with the link: what came is the run as far as it is known.
    if (s != ControllerLink::Status::Connected && active_) finish();
    if (s != ControllerLink::Status::Connected) recent_.clear();
  });
}

void TelemetryOverlay::onState() {
  const auto st = link_->controllerState();
  const auto reason = link_->controllerReason();
  if (!st) return;
  if (*st == ControllerState::kRunning && reason && *reason == link::StateReason::kCommanded &&
      !(active_ && startCycle_ == link_->stateCycle())) {
    if (active_) finish();
    // A new run from the cycle of START.
    Ts_ = link_->sampleTime();
    startCycle_ = link_->stateCycle();
    endCycle_.reset();
    faulted_ = false;
    params_.reset();
    trajectory_.reset();
    approach_ = 0;
    if (const ParamSet* p = link_->controllerParams()) {
      params_ = *p;
      // Where the robot stood at START: the newest row before it.
      Vec2 from(std::nan(""), std::nan(""));
      for (const auto& s : recent_)
        if (s.cycle <= startCycle_) from = Vec2(s.row[kX], s.row[kY]);
      try {
        trajectory_ = Trajectory::fromScenario(p->scenario);
        if (from.allFinite()) (void)Trajectory::fromScenario(p->scenario, from, &approach_);
      } catch (const std::exception&) {
        trajectory_.reset();  // the controller accepted it, so this should not happen
      }
    }
    trace_ = std::make_shared<Trace>();
    metrics_ = Metrics{};
    active_ = true;
    ++runs_;
    emit runStarted();
    // Rows of the run that came before its STATE.
    for (const auto& s : recent_) append(s);
    if (!trace_->rows.empty()) emit rowsAppended();
    return;
  }
  if (active_ && *st != ControllerState::kRunning && !endCycle_) {
    // The run ended at this cycle; its last rows may still be on the way.
    endCycle_ = link_->stateCycle();
    faulted_ = *st == ControllerState::kFault;
    finishTimer_->start(300);
  }
}

void TelemetryOverlay::append(const TelemetrySample& s) {
  if (!active_ || s.cycle < startCycle_) return;
  if (endCycle_ && s.cycle >= *endCycle_) return;
  const double t = static_cast<double>(s.cycle - startCycle_) * Ts_ - approach_;
  if (t < -1e-12) return;  // the approach to the scenario's start
  if (!trace_->rows.empty() && t <= trace_->rows.back()[kT]) return;  // seen already
  if (trace_->rows.size() >= kMaxRows) return;
  Trace::Row r = s.row;
  r[kT] = t;
  if (trajectory_) {
    const Reference ref = trajectory_->eval(t);
    r[kSegment] = ref.segment;
    r[kPart] = ref.part;
  } else {
    r[kSegment] = 0;
    r[kPart] = 0;
  }
  if (params_ && params_->saturation.mode == "static") {
    r[kUmaxX] = params_->saturation.u_max[0];
    r[kUmaxY] = params_->saturation.u_max[1];
  }
  trace_->rows.push_back(r);
}

void TelemetryOverlay::onRows() {
  const auto& rows = link_->latestRows();
  const double keep = link_->sampleTime() > 0 ? 0.5 / link_->sampleTime() : 2000;
  for (const auto& s : rows) {
    recent_.push_back(s);
    while (!recent_.empty() && static_cast<double>(s.cycle - std::min(s.cycle, recent_.front().cycle)) > keep)
      recent_.pop_front();
  }
  if (!active_) return;
  const size_t before = trace_->rows.size();
  for (const auto& s : rows) append(s);
  if (trace_->rows.size() > before) emit rowsAppended();
  if (endCycle_ && !rows.empty() && rows.back().cycle >= *endCycle_) finish();
}

void TelemetryOverlay::finish() {
  if (!active_) return;
  finishTimer_->stop();
  active_ = false;
  metrics_ = Metrics{};
  if (trajectory_ && trace_->rows.size() >= 2) {
    metrics_ = computeMetrics(*trace_, *trajectory_, params_ ? params_->simulation.settle_tolerance : 1e-4);
  } else {
    metrics_.reason = "no run to measure";
  }
  if (faulted_) {
    // The controller stopped the run (tracking error, torque, plant): as a diverged lane.
    metrics_.diverged = true;
    metrics_.t_diverged = trace_->rows.empty() ? 0.0 : trace_->rows.back()[kT];
    metrics_.reason = "the controller went to fault";
  }
  emit runFinished();
}

}  // namespace fivebar::ui
