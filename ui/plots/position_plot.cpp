#include "ui/plots/position_plot.h"

#include <qcustomplot.h>
#include <cmath>

#include "ui/model/mode_style.h"

namespace fivebar::ui {

bool sceneIsGoverned(const PlotScene& scene) {
  if (scene.params.governor.enabled) return true;
  for (const PlotLane& l : scene.lanes) {
    if (!l.trace) continue;
    for (const Trace::Row& r : l.trace->rows)
      if (std::isfinite(r[kSdot]) && r[kSdot] != 1.0) return true;
  }
  return false;
}

PositionPlot::PositionPlot(QWidget* parent)
    : TimeSeriesPlot("positions", tr("Positions x(t), y(t) (Fig. 10)"),
                     {tr("x [m]"), tr("y [m]"), tr("ṡ [–]")}, parent) {
  // The path speed: a third of the height of x or y, its range fixed (sdot is in [0, 1]).
  setRectStretch(kSdotRect, 0.45);
  setFixedValueRange(kSdotRect, 0.0, 1.05);
  QCPAxis* sAxis = axisRectAt(kSdotRect)->axis(QCPAxis::atLeft);
  auto ticker = QSharedPointer<QCPAxisTickerFixed>::create();
  ticker->setTickStep(0.5);
  sAxis->setTicker(ticker);
  setRectShown(kSdotRect, false);
  buildChannels(false, false);
}

void PositionPlot::buildChannels(bool governed, bool perLaneReference) {
  clearChannels();
  clearReferences();
  if (!governed) {
    // The nominal reference, evaluated from the trajectory (the paper's Fig. 10).
    addReference(
        0, [](const fivebar::Reference& r) { return r.x.x(); }, tr("reference"));
    addReference(
        1, [](const fivebar::Reference& r) { return r.x.y(); }, tr("reference"), false);
  } else {
    // The nominal timing, faint, so that the lag of the governed reference shows.
    const QPen nominal(QColor(150, 150, 150), 1.0, Qt::DotLine);
    addReference(
        0, [](const fivebar::Reference& r) { return r.x.x(); }, tr("nominal timing"), true,
        nominal);
    addReference(
        1, [](const fivebar::Reference& r) { return r.x.y(); }, tr("nominal timing"), false,
        nominal);
    // The governed reference, as the run saw it: the trace's x_ref, y_ref of the focus lane
    // (lookahead: the same for every lane; online: each lane has its own, drawn dashed in the
    // lane's colour).
    for (int rect = 0; rect < 2; ++rect) {
      const int col = rect == 0 ? kXref : kYref;
      Channel ref;
      ref.rect = rect;
      ref.value = [col](const Trace::Row& r) { return r[col]; };
      ref.name = tr("reference (governed)");
      ref.laneStyle = false;
      ref.style = Qt::DashLine;
      ref.color = referenceColor();
      ref.focusOnly = true;
      ref.legend = rect == 0;
      addChannel(ref);
      if (perLaneReference) {
        Channel own = ref;
        own.focusOnly = false;
        own.othersOnly = true;
        own.color = QColor();
        own.name.clear();
        own.suffix = tr("reference");
        own.legend = false;
        addChannel(own);
      }
    }
  }
  Channel x;
  x.value = [](const Trace::Row& r) { return r[kX]; };
  addChannel(x);
  Channel y;
  y.rect = 1;
  y.legend = false;
  y.value = [](const Trace::Row& r) { return r[kY]; };
  addChannel(y);
  if (governed) {
    // sdot per lane; a NaN (a controller's telemetry carries none) draws nothing.
    Channel s;
    s.rect = kSdotRect;
    s.legend = false;
    s.value = [](const Trace::Row& r) { return r[kSdot]; };
    addChannel(s);
  }
}

void PositionPlot::setScene(const PlotScene& scene) {
  governed_ = sceneIsGoverned(scene);
  buildChannels(governed_, governed_ && scene.params.governor.method == GovernorMethod::Online);
  setRectShown(kSdotRect, governed_);
  // Three rects share the height of two: the time ticks only under the last, fewer value ticks.
  for (int rect = 0; rect < 2; ++rect) {
    QCPAxisRect* r = axisRectAt(rect);
    r->axis(QCPAxis::atBottom)->setTickLabels(!governed_);
    r->axis(QCPAxis::atLeft)->ticker()->setTickCount(governed_ ? 3 : 5);
  }
  TimeSeriesPlot::setScene(scene);
  if (!governed_) return;
  // The full path speed, dashed.
  QCPAxisRect* rect = axisRectAt(kSdotRect);
  QCPGraph* one = plot()->addGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  one->setPen(QPen(referenceColor(), 1.0, Qt::DashLine));
  one->setName(tr("ṡ = 1"));
  one->removeFromLegend();
  one->setProperty("nocursor", true);
  one->setLayer(QStringLiteral("grid"));  // beneath the lanes
  one->setData({-1e9, 1e9}, {1.0, 1.0}, true);
}

}  // namespace fivebar::ui
