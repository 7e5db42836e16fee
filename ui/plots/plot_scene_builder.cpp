#include "ui/plots/plot_scene_builder.h"

#include "core/params/param_json.hpp"
#include "ui/link/telemetry_overlay.h"
#include "ui/model/mode_style.h"

namespace fivebar::ui {

PlotLane PlotSceneBuilder::modeLane(const std::string& mode) {
  const ModeStyle& st = modeStyle(mode);
  PlotLane lane;
  lane.mode = mode;
  lane.color = st.color;
  lane.pen = st.pen;
  lane.label = st.label;
  return lane;
}

PlotScene PlotSceneBuilder::study(const StudyResult& r) {
  PlotScene scene;
  scene.params = r.params;
  scene.trajectory = r.trajectory;
  scene.boundary = r.boundary;
  scene.live = false;
  for (const ModeRun& run : r.runs) {
    PlotLane lane = modeLane(run.mode);
    lane.trace = run.error.empty() ? run.trace.get() : nullptr;
    lane.finished = true;
    lane.metrics = run.metrics;
    lane.error = run.error;
    scene.lanes.push_back(lane);
  }
  scene.focusLane = runIndex(r, name(r.params.anti_windup.mode));
  return scene;
}

PlotScene PlotSceneBuilder::realtime(const ParamSet& params,
                                     const std::vector<RealtimeRunner::Lane>& lanes) {
  PlotScene scene;
  scene.params = params;
  scene.live = true;
  scene.boundary = workspaceBoundary(params.robot);
  for (size_t i = 0; i < lanes.size(); ++i) {
    const RealtimeRunner::Lane& l = lanes[i];
    PlotLane lane = modeLane(l.mode);
    lane.trace = l.sim ? &l.sim->trace() : nullptr;
    lane.error = l.error;
    if (l.sim && !scene.trajectory)
      scene.trajectory = std::make_shared<const Trajectory>(l.sim->trajectory());
    if (l.mode == name(params.anti_windup.mode)) scene.focusLane = static_cast<int>(i);
    scene.lanes.push_back(lane);
  }
  return scene;
}

PlotLane PlotSceneBuilder::controller(const TelemetryOverlay& overlay,
                                      const ParamSet& sceneParams) {
  PlotLane lane;
  lane.mode = "controller";
  lane.color = QColor(0x11, 0x11, 0x11);
  lane.pen = Qt::SolidLine;
  // The plots compare like with like only when the controller ran the studio's set.
  const bool same = overlay.params() && toJson(*overlay.params()) == toJson(sceneParams);
  lane.label = same ? tr("controller") : tr("controller (other set)");
  lane.trace = overlay.trace().get();
  lane.finished = overlay.finished();
  lane.metrics = overlay.metrics();
  // A run stopped before its end is drawn, but not measured against whole runs.
  if (lane.finished && !overlay.incomplete().isEmpty())
    lane.error = overlay.incomplete().toStdString();
  return lane;
}

}  // namespace fivebar::ui
