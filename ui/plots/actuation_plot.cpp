#include "ui/plots/actuation_plot.h"

#include <QComboBox>
#include <QHBoxLayout>

#include "ui/model/mode_style.h"

namespace fivebar::ui {

ActuationPlot::ActuationPlot(QWidget* parent)
    : TimeSeriesPlot("actuation", tr("Actuating variables u, v (Fig. 11)"),
                     {tr("u_x, v_x [m/s²]"), tr("u_y, v_y [m/s²]")}, parent) {
  setShortValueLabels({tr("x [m/s²]"), tr("y [m/s²]")});
  signals_ = new QComboBox(this);
  signals_->addItem(tr("v of all, u of focus mode"), static_cast<int>(Signals::FocusU));
  signals_->addItem(tr("v (out of the saturation)"), static_cast<int>(Signals::AllV));
  signals_->addItem(tr("u (into the saturation)"), static_cast<int>(Signals::AllU));
  signals_->addItem(tr("u and v of all modes"), static_cast<int>(Signals::AllUV));
  signals_->setToolTip(
      tr("Which signals to draw: u = input of the saturation, v = sat(u), its output"));
  header()->insertWidget(0, signals_);
  connect(signals_, &QComboBox::currentIndexChanged, this, [this] {
    PlotScene s = scene_;
    setScene(s);
    for (size_t l = 0; l < s.lanes.size(); ++l)
      if (s.lanes[l].trace) appendRows(static_cast<int>(l), 0, s.lanes[l].trace->size());
    fitAll();
    redraw();
  });
}

void ActuationPlot::setSignals(Signals s) {
  signals_->setCurrentIndex(signals_->findData(static_cast<int>(s)));
}

void ActuationPlot::rebuildChannels(const ParamSet& p) {
  clearChannels();
  const auto mode = static_cast<Signals>(signals_->currentData().toInt());
  const bool vAll = mode != Signals::AllU;
  const bool uAll = mode == Signals::AllU || mode == Signals::AllUV;
  const bool uFocus = mode == Signals::FocusU;
  for (int axis = 0; axis < 2; ++axis) {
    const int cu = axis == 0 ? kUx : kUy, cv = axis == 0 ? kVxSat : kVySat,
              cm = axis == 0 ? kUmaxX : kUmaxY;
    if (vAll) {
      Channel v;
      v.rect = axis;
      v.legend = axis == 0;
      v.suffix = uAll ? tr("v") : QString();
      v.value = [cv](const Trace::Row& r) { return r[cv]; };
      addChannel(v);
    }
    if (uAll || uFocus) {
      Channel u;
      u.rect = axis;
      u.legend = axis == 0;
      u.suffix = tr("u");
      u.laneStyle = false;
      u.style = Qt::DotLine;
      u.width = 1.0;
      u.focusOnly = uFocus;
      u.value = [cu](const Trace::Row& r) { return r[cu]; };
      addChannel(u);
    }
    // The bounds of the focus lane (they vary with the state in torque mode, eq. 24).
    const bool showLimits = p.saturation.mode == SaturationMode::Torque ||
                            p.saturation.u_max[static_cast<size_t>(axis)] < 1e3;
    if (showLimits) {
      for (int sign : {+1, -1}) {
        Channel m;
        m.rect = axis;
        m.legend = axis == 0 && sign > 0;
        m.suffix = tr("±uₘₐₓ");
        m.laneStyle = false;
        m.style = Qt::DashLine;
        m.width = 1.0;
        m.color = limitColor();
        m.focusOnly = true;
        m.extent = false;
        m.value = [cm, sign](const Trace::Row& r) { return sign * r[cm]; };
        addChannel(m);
      }
    }
    const double um = p.saturation.u_max[static_cast<size_t>(axis)];
    if (p.saturation.mode != SaturationMode::Torque && um < 1e3)
      setValueFloor(axis, -1.1 * um, 1.1 * um);
    else
      setValueFloor(axis, 0, 0);
  }
}

void ActuationPlot::setScene(const PlotScene& scene) {
  rebuildChannels(scene.params);
  TimeSeriesPlot::setScene(scene);
}

}  // namespace fivebar::ui
