#include "ui/plots/distortion_plot.h"

namespace fivebar::ui {

DistortionPlot::DistortionPlot(QWidget* parent)
    : TimeSeriesPlot("distortion", tr("Distortion d(t), eq. (23) (Fig. 12)"), {tr("d [mm]")},
                     parent) {
  Channel d;
  d.value = [](const Trace::Row& r) { return r[kD] * 1e3; };
  addChannel(d);
}

}  // namespace fivebar::ui
