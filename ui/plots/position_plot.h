#pragma once
// Trajectory tracking over time, the paper's Fig. 10: x_ref, y_ref (dashed) and the actual
// positions of every mode.

#include "ui/plots/time_series_plot.h"

namespace fivebar::ui {

class PositionPlot : public TimeSeriesPlot {
  Q_OBJECT

 public:
  explicit PositionPlot(QWidget* parent = nullptr);
};

}  // namespace fivebar::ui
