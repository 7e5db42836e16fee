#pragma once
// The distortion d(t) = dist(x_act(t), x_traj) of eq. (23), the paper's Fig. 12.

#include "ui/plots/time_series_plot.h"

namespace fivebar::ui {

class DistortionPlot : public TimeSeriesPlot {
  Q_OBJECT

 public:
  explicit DistortionPlot(QWidget* parent = nullptr);
};

}  // namespace fivebar::ui
