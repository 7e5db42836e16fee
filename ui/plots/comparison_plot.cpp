#include "ui/plots/comparison_plot.h"

#include <qcustomplot.h>
#include <QComboBox>
#include <QHBoxLayout>
#include <algorithm>
#include <cmath>

#include "ui/model/divergence.h"
#include "ui/model/mode_style.h"

namespace fivebar::ui {

QString prettyMetricLabel(const std::string& name) {
  if (name == "d_max") return QStringLiteral("d_max");
  if (name == "area") return QStringLiteral("Δ_A");
  if (name == "d_lat_max") return QStringLiteral("d_lat,max");
  if (name == "dxd_max") return QStringLiteral("|Δẋ|_max");
  if (name == "delta_max") return QStringLiteral("|δ|_max");
  if (name == "cycle_time") return QStringLiteral("t_cycle");
  if (name == "t_sat") return QStringLiteral("t_sat");
  return QString::fromStdString(metricLabel(name));
}

QString numberWithPowerOfTen(double v, int digits) {
  if (!std::isfinite(v)) return QStringLiteral("—");
  const double a = std::abs(v);
  if (a == 0 || (a >= 1e-3 && a < std::pow(10.0, digits))) return QString::number(v, 'g', digits);
  if (a >= 1e-3 && a < 1e4) return QString::number(v, 'f', 0);  // 3180, not 3.18e+03
  // 1.35e+04 -> 1.35·10⁴ (one line: no 'e' for QCustomPlot to typeset over two lines).
  int e = static_cast<int>(std::floor(std::log10(a)));
  QString mant = QString::number(v / std::pow(10.0, e), 'g', digits);
  if (mant == "10" || mant == "-10") {  // rounding carried into the next power
    ++e;
    mant = QString::number(v / std::pow(10.0, e), 'g', digits);
  }
  return mant + QStringLiteral("·10") + superscript(e);
}

QString superscript(int n) {
  static const QChar digits[] = {QChar(0x2070), QChar(0x00B9), QChar(0x00B2), QChar(0x00B3),
                                 QChar(0x2074), QChar(0x2075), QChar(0x2076), QChar(0x2077),
                                 QChar(0x2078), QChar(0x2079)};
  QString out;
  if (n < 0) out += QChar(0x207B);  // superscript minus
  for (const QChar c : QString::number(std::abs(n))) out += digits[c.digitValue()];
  return out;
}

namespace {

// Pixels per metric group from which the tick labels carry the reference's value, and below
// which the names are slanted.
constexpr double kValuesWidth = 66;
constexpr double kSlantWidth = 58;
constexpr int kValuePt = 7;  // the values on the bars

// Display value and unit of a metric (metrics are SI; the tables use the units of metricUnit:
// mm for the distances, d_max, d_lat_max and overshoot, and mm² for the area).
std::pair<double, QString> display(const std::string& name, double v) {
  const std::string unit = metricUnit(name);
  if (unit == "mm") return {v * 1e3, QStringLiteral("mm")};
  if (unit == "mm^2") return {v * 1e6, QStringLiteral("mm²")};
  if (unit == "m/s^2") return {v, QStringLiteral("m/s²")};
  return {v, QString::fromStdString(unit)};
}

}  // namespace

ComparisonPlot::ComparisonPlot(QWidget* parent)
    : PlotPanel("comparison", tr("Comparison of the modes (Fig. 14)"), parent) {
  QCustomPlot* p = plot();
  p->yAxis->setLabel(tr("relative to reference mode [–]"));
  p->axisRect()->setRangeZoom(Qt::Vertical);
  p->axisRect()->setRangeDrag(Qt::Vertical);
  p->xAxis->grid()->setVisible(false);
  p->xAxis->setSubTicks(false);
  p->xAxis->setTickLength(0, 3);
  setLegendOnTop();
  caption_ = new QCPTextElement(p, QString(), QFont(font().family(), 8));
  caption_->setMargins(QMargins(8, 0, 8, 2));
  p->plotLayout()->addElement(p->plotLayout()->rowCount(), 0, caption_);
  p->plotLayout()->setRowStretchFactor(p->plotLayout()->rowCount() - 1, 0.001);
  norm_ = new QComboBox(this);
  norm_->setSizeAdjustPolicy(QComboBox::AdjustToContents);
  norm_->setToolTip(tr("Every metric is divided by this mode's value (the paper: (b), saturated)"));
  header()->insertWidget(0, new QLabel(tr("Normalize to"), this));
  header()->insertWidget(1, norm_);
  connect(norm_, &QComboBox::activated, this, [this] {
    rebuild();
    fitAll();
    redraw();
  });
  // The room for the values above the bars is in pixels: fitted again before each replot
  // (with the axis rect of the last one) until the user zooms or pans.
  connect(p, &QCustomPlot::beforeReplot, this, [this] {
    if (autoFitting()) fitAll();
  });
}

QString ComparisonPlot::normalizeTo() const {
  return norm_->currentData().toString();
}

void ComparisonPlot::setNormalizeTo(const QString& mode) {
  const int i = norm_->findData(mode);
  if (i >= 0) norm_->setCurrentIndex(i);
  rebuild();
  fitAll();
  redraw();
}

double ComparisonPlot::barValue(int lane, int metric) const {
  if (lane < 0 || lane >= static_cast<int>(values_.size())) return nan();
  const auto& v = values_[static_cast<size_t>(lane)];
  return metric >= 0 && metric < static_cast<int>(v.size()) ? v[static_cast<size_t>(metric)]
                                                            : nan();
}

void ComparisonPlot::setScene(const PlotScene& scene) {
  QString previous = norm_->count() ? normalizeTo() : QStringLiteral("saturated");
  // The choices again only when the lanes changed (not at every parameter change).
  bool same = norm_->count() == static_cast<int>(scene.lanes.size());
  for (int k = 0; same && k < norm_->count(); ++k) {
    const PlotLane& l = scene.lanes[static_cast<size_t>(k)];
    same = norm_->itemData(k).toString() == QString::fromStdString(l.mode) &&
           norm_->itemText(k) == l.label;
  }
  norm_->blockSignals(true);
  if (!same) {
    norm_->clear();
    for (const auto& l : scene.lanes)
      norm_->addItem(modeIcon(l.mode), l.label, QString::fromStdString(l.mode));
  }
  int i = norm_->findData(previous);
  if (i < 0) i = norm_->findData(QStringLiteral("saturated"));
  norm_->setCurrentIndex(std::max(0, i));
  norm_->blockSignals(false);
  PlotPanel::setScene(scene);
  rebuild();
}

void ComparisonPlot::appendRows(int, size_t, size_t) {}

void ComparisonPlot::laneFinished(int lane) {
  // A finished study arrives complete (setScene built the bars); real-time lanes, and the
  // controller's run beside a study, end one by one.
  const auto l = static_cast<size_t>(lane);
  if (scene_.live || l >= finishedAtBuild_.size() || !finishedAtBuild_[l]) rebuild();
}

void ComparisonPlot::rebuild() {
  rebuilt_ = true;
  QCustomPlot* p = plot();
  p->clearPlottables();
  p->clearItems();
  PlotPanel::setScene(scene_);
  const auto& names = metricNames();
  const size_t nl = scene_.lanes.size(), nm = names.size();
  values_.assign(nl, std::vector<double>(nm, nan()));
  finishedAtBuild_.assign(nl, false);
  for (size_t l = 0; l < nl; ++l) finishedAtBuild_[l] = scene_.lanes[l].finished;

  // The reference: the chosen mode, or (diverged / unfinished) awcs, then the first usable lane.
  const auto usable = [&](int l) {
    const PlotLane& pl = scene_.lanes[static_cast<size_t>(l)];
    return pl.finished && pl.error.empty() && !pl.metrics.diverged;
  };
  refLane_ = -1;
  QString note;
  for (size_t l = 0; l < nl; ++l)
    if (QString::fromStdString(scene_.lanes[l].mode) == normalizeTo() &&
        usable(static_cast<int>(l)))
      refLane_ = static_cast<int>(l);
  if (refLane_ < 0) {
    for (size_t l = 0; l < nl && refLane_ < 0; ++l)
      if (scene_.lanes[l].mode == "awcs" && usable(static_cast<int>(l)))
        refLane_ = static_cast<int>(l);
    for (size_t l = 0; l < nl && refLane_ < 0; ++l)
      if (usable(static_cast<int>(l))) refLane_ = static_cast<int>(l);
    for (size_t l = 0; l < nl; ++l) {
      const PlotLane& pl = scene_.lanes[l];
      if (QString::fromStdString(pl.mode) == normalizeTo() && pl.finished && pl.metrics.diverged &&
          refLane_ >= 0)
        note = tr("%1 diverged at t = %2 s: normalized to %3")
                   .arg(pl.label)
                   .arg(pl.metrics.t_diverged, 0, 'f', 3)
                   .arg(scene_.lanes[static_cast<size_t>(refLane_)].label);
    }
  }

  updateTicks();

  const int drawn = static_cast<int>(nl);
  width_ = drawn > 0 ? 0.8 / drawn : 0.8;
  const QFont valueFont(font().family(), kValuePt);
  for (size_t l = 0; l < nl; ++l) {
    const PlotLane& pl = scene_.lanes[l];
    auto* bars = new QCPBars(p->xAxis, p->yAxis);
    bars->setWidthType(QCPBars::wtPlotCoords);
    bars->setWidth(width_ * 0.92);
    bars->setPen(QPen(pl.color.darker(125), 1));
    bars->setBrush(pl.color);
    QString name = pl.label;
    if (!pl.error.empty())
      name += pl.trace ? QStringLiteral(" (%1)").arg(QString::fromStdString(pl.error))
                       : tr(" (not run)");
    else if (pl.metrics.diverged && pl.finished)
      name += "\n(" + divergenceLabel(pl.metrics) + ")";
    else if (!pl.finished)
      name += tr(" (running)");
    bars->setName(name);
    if (!usable(static_cast<int>(l)) || refLane_ < 0) continue;
    const double offset = (static_cast<double>(l) - (drawn - 1) / 2.0) * width_;
    QVector<double> keys, vals;
    for (size_t m = 0; m < nm; ++m) {
      const double base =
          metricValue(scene_.lanes[static_cast<size_t>(refLane_)].metrics, names[m]);
      const double v = metricValue(pl.metrics, names[m]);
      const double r = (std::isfinite(v) && std::isfinite(base) && base > 0) ? v / base : nan();
      values_[l][m] = r;
      if (!std::isfinite(r)) continue;
      keys << static_cast<double>(m) + offset;
      vals << std::min(r, kCap);
      // The value on the bar (clipped bars say how far they go).
      // Vertical, so that narrow bars keep readable labels.
      auto* t = new QCPItemText(p);
      t->setFont(valueFont);
      t->setColor(r > kCap ? QColor(0xb0, 0x00, 0x00) : QColor(0x30, 0x30, 0x30));
      t->setPositionAlignment(Qt::AlignLeft | Qt::AlignVCenter);
      t->setRotation(-90);
      t->setPadding(QMargins(3, 0, 0, 0));
      t->position->setCoords(static_cast<double>(m) + offset, std::min(r, kCap));
      // Small ratios are the interesting ones (AWCA's distortion area): two significant digits.
      t->setText(r >= 10 ? QString::number(r, 'f', 0)
                         : (r >= 0.1 ? QString::number(r, 'f', 2) : QString::number(r, 'g', 2)));
      t->setClipToAxisRect(true);
    }
    bars->setData(keys, vals);
  }
  // The reference level and the note.
  auto* one = new QCPItemStraightLine(p);
  one->point1->setCoords(-1, 1);
  one->point2->setCoords(1, 1);
  one->setPen(QPen(referenceColor(), 1, Qt::DashLine));
  bool running = false;
  for (const auto& l : scene_.lanes) running = running || (!l.finished && l.trace);
  QString caption;
  if (refLane_ < 0)
    caption = running ? tr("The bars appear when the runs have ended.")
                      : tr("No finished run to normalize to.");
  else if (!note.isEmpty())
    caption = note + tr(" (dashed: 1)");
  else
    caption = tr("Each metric divided by its value for %1 (dashed: 1)")
                  .arg(scene_.lanes[static_cast<size_t>(refLane_)].label);
  caption_->setText(caption);
  caption_->setTextColor(note.isEmpty() && refLane_ >= 0 ? QColor(0x30, 0x30, 0x30)
                                                         : QColor(0xb0, 0x00, 0x00));
  p->yAxis->setLabel(
      refLane_ >= 0
          ? tr("relative to %1 [–]").arg(scene_.lanes[static_cast<size_t>(refLane_)].label)
          : tr("relative [–]"));
}

void ComparisonPlot::updateTicks() {
  QCustomPlot* p = plot();
  const auto& names = metricNames();
  valuesInTicks_ = width() / static_cast<double>(names.size() + 1) >= kValuesWidth;
  auto ticker = QSharedPointer<QCPAxisTickerText>::create();
  for (size_t m = 0; m < names.size(); ++m) {
    QString label = prettyMetricLabel(names[m]);
    if (refLane_ >= 0 && valuesInTicks_) {
      const auto [v, unit] = display(
          names[m], metricValue(scene_.lanes[static_cast<size_t>(refLane_)].metrics, names[m]));
      label += std::isfinite(v) ? QStringLiteral("\n%1 %2").arg(numberWithPowerOfTen(v, 3), unit)
                                : QStringLiteral("\n—");
    }
    ticker->addTick(static_cast<double>(m), label);
  }
  p->xAxis->setTicker(ticker);
  p->xAxis->setTickLabelFont(QFont(font().family(), 8));
  // Narrow: the names slanted, so that they do not run into each other.
  p->xAxis->setTickLabelRotation(
      width() / static_cast<double>(names.size() + 1) >= kSlantWidth ? 0 : -30);
}

void ComparisonPlot::resizeEvent(QResizeEvent* event) {
  PlotPanel::resizeEvent(event);
  const double group = width() / static_cast<double>(metricNames().size() + 1);
  const bool values = group >= kValuesWidth;
  const bool slanted = group < kSlantWidth;
  if (values != valuesInTicks_ || slanted != (plot()->xAxis->tickLabelRotation() != 0)) {
    updateTicks();
    redraw();
  }
}

void ComparisonPlot::fitAll() {
  QCustomPlot* p = plot();
  double top = 1.0;
  for (const auto& lane : values_)
    for (double v : lane)
      if (std::isfinite(v)) top = std::max(top, std::min(v, kCap));
  p->xAxis->setRange(-0.6, static_cast<double>(metricNames().size()) - 0.4);
  // Room above the tallest bar for its value, written upwards (30 % of a low plot clipped it).
  const double h = p->axisRect()->height();
  const double label =
      QFontMetrics(QFont(font().family(), kValuePt)).horizontalAdvance(QStringLiteral("0.000")) + 6;
  double upper = top * 1.3;
  if (h > 2 * label) upper = std::max(upper, top * h / (h - label));
  p->yAxis->setRange(0, upper);
}

QString ComparisonPlot::cursorText(double x, double y) const {
  (void)y;
  const auto& names = metricNames();
  const int m = static_cast<int>(std::lround(x));
  if (m < 0 || m >= static_cast<int>(names.size()) || scene_.lanes.empty()) return {};
  const int n = static_cast<int>(scene_.lanes.size());
  const int l = std::clamp(static_cast<int>(std::floor((x - m) / width_ + n / 2.0)), 0, n - 1);
  const PlotLane& pl = scene_.lanes[static_cast<size_t>(l)];
  const auto [v, unit] = display(names[static_cast<size_t>(m)],
                                 metricValue(pl.metrics, names[static_cast<size_t>(m)]));
  const double r = barValue(l, m);
  return tr("%1, %2\n= %3 %4 (%5×)")
      .arg(pl.label, prettyMetricLabel(names[static_cast<size_t>(m)]))
      .arg(v, 0, 'g', 4)
      .arg(unit)
      .arg(std::isfinite(r) ? QString::number(r, 'f', 3) : QStringLiteral("—"));
}

}  // namespace fivebar::ui
