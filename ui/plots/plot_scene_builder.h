#pragma once
// The scenes the plots are given, built from what was simulated or measured: a finished study
// (instant runs), the real-time runner's lanes at t = 0, and the controller's run (telemetry).
// This is the one place that decides how a lane looks (its colour, dash and name: the mode's
// ModeStyle, or the controller's); the plots choose only the widths of their curves.

#include <QCoreApplication>
#include <string>
#include <vector>

#include "ui/model/realtime_runner.h"
#include "ui/model/study.h"
#include "ui/plots/plot_scene.h"

namespace fivebar::ui {

class TelemetryOverlay;

class PlotSceneBuilder {
  Q_DECLARE_TR_FUNCTIONS(PlotSceneBuilder)

 public:
  /// A lane of `mode` in the mode's style (ui/model/mode_style), with no trace yet.
  static PlotLane modeLane(const std::string& mode);
  /// A finished study: one finished lane per run (no trace for a run that could not start).
  static PlotScene study(const StudyResult& r);
  /// A real-time run of `params`, at its start: one growing lane per runner lane.
  static PlotScene realtime(const ParamSet& params, const std::vector<RealtimeRunner::Lane>& lanes);
  /// The controller's run, current or last, as a lane beside those of `sceneParams`. Call only
  /// when the overlay has a trace.
  static PlotLane controller(const TelemetryOverlay& overlay, const ParamSet& sceneParams);
};

}  // namespace fivebar::ui
