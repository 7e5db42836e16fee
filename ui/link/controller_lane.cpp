#include "ui/link/controller_lane.h"

#include <QTimer>

#include "ui/link/link_panel.h"
#include "ui/link/telemetry_overlay.h"
#include "ui/plots/plot_panel.h"
#include "ui/plots/plot_scene_builder.h"

namespace fivebar::ui {

ControllerLane::ControllerLane(TelemetryOverlay* overlay, LinkPanel* panel,
                               std::vector<PlotPanel*> plots, QObject* parent)
    : QObject(parent), overlay_(overlay), panel_(panel), plots_(std::move(plots)) {
  flush_ = new QTimer(this);
  flush_->setSingleShot(true);
  flush_->setInterval(40);  // the controller's rows drawn at 25 Hz at most
  connect(flush_, &QTimer::timeout, this, &ControllerLane::flush);
  connect(overlay_, &TelemetryOverlay::runStarted, this, &ControllerLane::sceneOutdated);
  connect(overlay_, &TelemetryOverlay::rowsAppended, this, [this] {
    if (lane_ >= 0 && !flush_->isActive()) flush_->start();
  });
  // The lane again, finished: its metrics, and whether it was a whole run.
  connect(overlay_, &TelemetryOverlay::runFinished, this, &ControllerLane::sceneOutdated);
  connect(panel_, &LinkPanel::overlayToggled, this, &ControllerLane::sceneOutdated);
}

void ControllerLane::addTo(PlotScene& scene) {
  lane_ = -1;
  appended_ = 0;
  trace_ = overlay_->trace();
  if (!trace_ || !panel_->overlayEnabled()) return;
  scene.lanes.push_back(PlotSceneBuilder::controller(*overlay_, scene.params));
  lane_ = static_cast<int>(scene.lanes.size()) - 1;
  appended_ = trace_->size();
}

void ControllerLane::append(PlotPanel* p, size_t from, size_t to) {
  if (lane_ < 0 || to <= from) return;
  // A growing trace goes to the plots in pieces: never as one "whole run" (from 0 to the end),
  // which plots may draw simplified, with no room for rows that follow.
  const bool growing = !overlay_->finished() || overlay_->trace() != trace_;
  if (from == 0 && growing && to > 1) {
    p->appendRows(lane_, 0, 1);
    from = 1;
  }
  p->appendRows(lane_, from, to);
}

void ControllerLane::flush() {
  if (lane_ < 0 || !trace_ || overlay_->trace() != trace_) return;
  const size_t n = trace_->size();
  if (n <= appended_) return;
  for (PlotPanel* p : plots_) {
    append(p, appended_, n);
    p->redraw();
  }
  appended_ = n;
}

}  // namespace fivebar::ui
