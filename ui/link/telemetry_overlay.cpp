#include "ui/link/telemetry_overlay.h"

#include <QTimer>
#include <cmath>
#include <limits>

namespace fivebar::ui {

using link::ControllerState;

TelemetryOverlay::TelemetryOverlay(ControllerLink* link, QObject* parent)
    : QObject(parent), link_(link) {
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
      !(active_ && startStateCycle_ == link_->stateCycle())) {
    if (active_) finish();
    // A new run from the cycle of START.
    Ts_ = link_->sampleTime();
    startCycle_ = startStateCycle_ = link_->stateCycle();
    endCycle_.reset();
    endReason_.reset();
    incomplete_.clear();
    note_.clear();
    faulted_ = false;
    params_.reset();
    trajectory_.reset();
    approach_ = 0;
    if (const ParamSet* p = link_->controllerParams()) {
      params_ = *p;
      try {
        trajectory_ = Trajectory::fromScenario(p->scenario);
      } catch (const std::exception&) {
        trajectory_.reset();  // the controller accepted it, so this should not happen
      }
    }
    // The approach (if any) is known once the row before START is: the controller started
    // the run from the position it measured in that cycle. Rows in flight may still bring it.
    startPending_ = true;
    before_.reset();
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
    endReason_ = reason;
    faulted_ = *st == ControllerState::kFault;
    finishTimer_->start(300);
  }
}

void TelemetryOverlay::resolveStart(const TelemetrySample& first) {
  startPending_ = false;
  approach_ = 0;
  // The newest row before START (the one of cycle start - 1 at full rate); without it, the
  // first row of the run (the robot is at rest when it starts).
  const TelemetrySample& at = before_ ? *before_ : first;
  const Vec2 from(at.row[kX], at.row[kY]);
  if (params_ && from.allFinite()) {
    try {
      (void)Trajectory::fromScenario(params_->scenario, from, &approach_);
    } catch (const std::exception&) {
      approach_ = 0;
    }
  }
  if (!before_)
    note_ = tr("no telemetry before START: the approach, if any, is estimated from the first row");
}

void TelemetryOverlay::append(const TelemetrySample& s) {
  if (!active_) return;
  if (s.cycle < startCycle_) {
    if (startPending_ && (!before_ || s.cycle > before_->cycle)) before_ = s;
    return;
  }
  if (startPending_ && s.row[kSdot] == 0) {
    // A governed run being prepared (link 1.2: sdot 0, the controller holds the pose of
    // START): its time starts with the first row that moves on the path.
    startCycle_ = s.cycle + 1;
    return;
  }
  if (startPending_) resolveStart(s);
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
    // The controller's reference must be the scenario's at the same time, else the time axis
    // is off (an approach the studio did not foresee).
    const double mismatch = std::hypot(r[kXref] - ref.x.x(), r[kYref] - ref.x.y());
    if (std::isfinite(mismatch) && mismatch > 1e-6 && note_.isEmpty())
      note_ = tr("the controller's reference differs from the scenario's by %1 mm at t = %2 s: "
                 "the time axis may be shifted")
                  .arg(mismatch * 1e3, 0, 'g', 3)
                  .arg(t, 0, 'f', 4);
  } else {
    r[kSegment] = 0;
    r[kPart] = 0;
  }
  if (params_ && params_->saturation.mode == SaturationMode::Static) {
    r[kUmaxX] = params_->saturation.u_max[0];
    r[kUmaxY] = params_->saturation.u_max[1];
  }  // eq. (24) bounds depend on the state: not in the telemetry, t_sat unknown (NaN)
  trace_->rows.push_back(r);
}

void TelemetryOverlay::onRows() {
  const auto& rows = link_->latestRows();
  const double keep = link_->sampleTime() > 0 ? 0.5 / link_->sampleTime() : 2000;
  for (const auto& s : rows) {
    recent_.push_back(s);
    while (!recent_.empty() &&
           (static_cast<double>(s.cycle - std::min(s.cycle, recent_.front().cycle)) > keep ||
            recent_.size() > kRecentMax))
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
    metrics_ = computeMetrics(*trace_, *trajectory_,
                              params_ ? params_->simulation.settle_tolerance : 1e-4);
  } else {
    metrics_.reason = "no run to measure";
  }
  if (params_ && params_->saturation.mode != SaturationMode::Static) metrics_.t_sat = std::nan("");
  if (endReason_ && *endReason_ != link::StateReason::kRunComplete && !faulted_)
    incomplete_ =
        tr("stopped (%1)").arg(QString::fromUtf8(link::stateReasonName(*endReason_).data()));
  else if (!endReason_ && !faulted_)
    incomplete_ = tr("cut off (link lost)");
  if (faulted_) {
    // The controller stopped the run (tracking error, torque, plant): as a diverged lane.
    metrics_.diverged = true;
    metrics_.t_diverged = trace_->rows.empty() ? 0.0 : trace_->rows.back()[kT];
    metrics_.reason = "the controller went to fault";
  }
  emit runFinished();
}

}  // namespace fivebar::ui
