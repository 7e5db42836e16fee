#pragma once
// What every plot is told before it draws a run: the lanes (one per mode, with its style and
// its growing or finished trace), the trajectory, the workspace and the parameters.

#include <QColor>
#include <QString>
#include <memory>
#include <string>
#include <vector>

#include "core/control/trajectory.hpp"
#include "core/model/workspace_boundary.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/metrics.hpp"
#include "core/sim/trace.hpp"

namespace fivebar::ui {

struct PlotLane {
  std::string mode;
  QColor color;
  Qt::PenStyle pen = Qt::SolidLine;
  QString label;
  /// The lane's trace; it may grow (real time) but lives as long as the scene.
  const Trace* trace = nullptr;
  /// Set once the run is over.
  bool finished = false;
  Metrics metrics;
  std::string error;  ///< the lane could not start
};

struct PlotScene {
  ParamSet params;
  std::vector<PlotLane> lanes;
  std::shared_ptr<const Trajectory> trajectory;
  std::shared_ptr<const WorkspaceBoundary> boundary;
  int focusLane = -1;  ///< the lane of params.anti_windup.mode, or -1
  bool live = false;   ///< real time (plots scroll), else a finished study
};

}  // namespace fivebar::ui
