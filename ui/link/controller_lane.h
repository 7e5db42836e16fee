#pragma once
// The controller's run (TelemetryOverlay) as one more lane of every plot, beside the local
// simulation: added to each new scene while the link panel's overlay is on, its rows handed to
// the plots as they arrive (drawn at 25 Hz at most), and a new scene asked for when a run
// starts or ends or the overlay is toggled.

#include <QObject>
#include <memory>
#include <vector>

#include "core/sim/trace.hpp"
#include "ui/plots/plot_scene.h"

class QTimer;

namespace fivebar::ui {

class LinkPanel;
class PlotPanel;
class TelemetryOverlay;

class ControllerLane : public QObject {
  Q_OBJECT

 public:
  ControllerLane(TelemetryOverlay* overlay, LinkPanel* panel, std::vector<PlotPanel*> plots,
                 QObject* parent = nullptr);

  /// Appends the lane to a new scene when there is a run to show and the overlay is on (it is
  /// then lane()); otherwise lane() is -1. Once per scene, before the plots are given it.
  void addTo(PlotScene& scene);
  /// Hands the rows so far to `p`, just given the scene of the last addTo().
  void showRows(PlotPanel* p) { append(p, 0, appended_); }
  /// The lane's index in the scene on screen (-1: none).
  int lane() const { return lane_; }
  /// Rows handed to the plots.
  size_t rowsShown() const { return appended_; }

 signals:
  /// The lane changed beyond new rows (a run started or ended, the overlay was toggled): the
  /// scene on screen is to be built again.
  void sceneOutdated();

 private:
  void append(PlotPanel* p, size_t from, size_t to);
  void flush();

  TelemetryOverlay* overlay_;
  LinkPanel* panel_;
  std::vector<PlotPanel*> plots_;
  std::shared_ptr<const Trace> trace_;  // the trace of the lane on screen
  int lane_ = -1;
  size_t appended_ = 0;
  QTimer* flush_ = nullptr;
};

}  // namespace fivebar::ui
