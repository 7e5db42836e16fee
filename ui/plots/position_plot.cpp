#include "ui/plots/position_plot.h"

namespace fivebar::ui {

PositionPlot::PositionPlot(QWidget* parent)
    : TimeSeriesPlot("positions", tr("Positions x(t), y(t) (Fig. 10)"), {tr("x [m]"), tr("y [m]")},
                     parent) {
  addReference(
      0, [](const fivebar::Reference& r) { return r.x.x(); }, tr("reference"));
  addReference(
      1, [](const fivebar::Reference& r) { return r.x.y(); }, tr("reference"), false);
  Channel x;
  x.value = [](const Trace::Row& r) { return r[kX]; };
  addChannel(x);
  Channel y;
  y.rect = 1;
  y.legend = false;
  y.value = [](const Trace::Row& r) { return r[kY]; };
  addChannel(y);
}

}  // namespace fivebar::ui
