#pragma once
// Trajectory tracking over time, the paper's Fig. 10: x_ref, y_ref (dashed) and the actual
// positions of every mode. With the path-speed governor (beyond the paper, docs/governor.md)
// the reference drawn is the governed one of the trace (its x_ref, y_ref columns: it lags
// where the governor slowed the path down; the nominal timing dotted grey beside it), and a
// third, shorter axis rect below shows the path speed sdot(t) of every lane, in [0, 1.05]
// with a dashed line at 1. Without the governor the plot is the paper's.

#include "ui/plots/time_series_plot.h"

namespace fivebar::ui {

class PositionPlot : public TimeSeriesPlot {
  Q_OBJECT

 public:
  explicit PositionPlot(QWidget* parent = nullptr);

  void setScene(const PlotScene& scene) override;

  /// The sdot(t) rect is shown (the scene's set has the governor on, or a lane's sdot is
  /// not 1).
  bool sdotShown() const { return rectShown(kSdotRect); }
  /// The reference is drawn from the trace's (governed) x_ref, y_ref columns.
  bool governedReference() const { return governed_; }

  static constexpr int kSdotRect = 2;

 private:
  void buildChannels(bool governed, bool perLaneReference);
  bool governed_ = false;
};

/// Whether the scene's runs are governed: the set has the governor on, or some lane's trace
/// has a finite sdot other than 1 (a run made with another set).
bool sceneIsGoverned(const PlotScene& scene);

}  // namespace fivebar::ui
