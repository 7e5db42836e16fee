#pragma once
// The actuating variables per axis, the paper's Fig. 11: u into the saturation and v out of it,
// with the bounds +-u_max (static, or from eq. (24) in torque mode).

#include "ui/plots/time_series_plot.h"

class QComboBox;

namespace fivebar::ui {

class ActuationPlot : public TimeSeriesPlot {
  Q_OBJECT

 public:
  explicit ActuationPlot(QWidget* parent = nullptr);
  void setScene(const PlotScene& scene) override;

  enum class Signals { FocusU, AllV, AllU, AllUV };
  void setSignals(Signals s);

 private:
  void rebuildChannels(const ParamSet& p);
  QComboBox* signals_ = nullptr;
};

}  // namespace fivebar::ui
