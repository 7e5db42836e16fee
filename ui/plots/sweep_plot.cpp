#include "ui/plots/sweep_plot.h"

#include <qcustomplot.h>
#include <QLabel>
#include <QToolTip>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "core/params/schema.hpp"
#include "ui/model/mode_style.h"

namespace fivebar::ui {
namespace {

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

QString num(double v) {
  return QString::number(v, 'g', 6);
}

QString axisTitle(const std::string& path) {
  const std::string u = unitOf(path);
  return u.empty() ? q(path) : QStringLiteral("%1 [%2]").arg(q(path), q(u));
}

const QColor kDiverged(200, 30, 30);
const QColor kLimitCycle(120, 0, 160);
const QColor kSkipped(205, 205, 205);

}  // namespace

SweepPlot::SweepPlot(QWidget* parent) : PlotPanel("sweep", tr("Sweep"), parent) {
  QCustomPlot* p = plot();
  p->legend->setVisible(false);
  scale_ = new QCPColorScale(p);
  scale_->setType(QCPAxis::atRight);
  scale_->setVisible(false);
  scale_->axis()->setLabelFont(QFont(font().family(), 8));
  scale_->axis()->setTickLabelFont(QFont(font().family(), 8));
  auto* group = new QCPMarginGroup(p);
  p->axisRect()->setMarginGroup(QCP::msBottom | QCP::msTop, group);
  scale_->setMarginGroup(QCP::msBottom | QCP::msTop, group);
  auto* caption = new QCPTextElement(
      p,
      tr("hatched: diverged  ·  outlined: limit cycle (eq. 16)  ·  grey: refused by a bound  ·  "
         "blank: cycle not completed  ·  ✛ current set"),
      QFont(font().family(), 8));
  caption->setMargins(QMargins(8, 0, 8, 2));
  caption->setTextColor(QColor(0x30, 0x30, 0x30));
  p->plotLayout()->addElement(1, 0, caption);
  p->plotLayout()->setRowStretchFactor(1, 0.001);

  flat_ = new QLabel(this);
  flat_->setObjectName("sweep_flat_label");
  flat_->setWordWrap(true);
  flat_->setStyleSheet(
      "QLabel { background: #fff4d6; border: 1px solid #d9a400; padding: 3px; color: #5a4500; }");
  flat_->hide();
  if (auto* box = qobject_cast<QVBoxLayout*>(layout())) box->insertWidget(1, flat_);

  connect(p, &QCustomPlot::mousePress, this, [this](QMouseEvent* e) { pressPos_ = e->position(); });
  connect(p, &QCustomPlot::mouseRelease, this, [this](QMouseEvent* e) {
    if (e->button() != Qt::LeftButton) return;
    if ((e->position() - pressPos_).manhattanLength() > 4) return;  // a drag
    const long i = pointAt(e->position());
    if (i >= 0 && rowOf(static_cast<size_t>(i))) emit pointClicked(static_cast<qulonglong>(i));
  });
  connect(p, &QCustomPlot::mouseMove, this, [this](QMouseEvent* e) {
    if (e->buttons() != Qt::NoButton) return;
    const long i = pointAt(e->position());
    if (i < 0) {
      QToolTip::hideText();
      return;
    }
    QToolTip::showText(e->globalPosition().toPoint(), pointText(static_cast<size_t>(i)), plot());
  });
}

void SweepPlot::setRun(SweepRunPtr run, const ParamSet& current) {
  run_ = std::move(run);
  current_ = current;
  rebuild();
  fitAll();
  redraw();
}

void SweepPlot::setCurrent(const ParamSet& current) {
  current_ = current;
  if (!run_) return;
  rebuild();
  redraw();
}

std::vector<double> SweepPlot::edges(size_t k) const {
  const std::vector<double>& v = values_[k];
  const bool lg = run_->spec.axes[k].log;
  std::vector<double> e(v.size() + 1);
  if (v.size() == 1) {
    const double w = lg ? 1.5 : std::max(std::abs(v[0]) * 0.1, 1e-9);
    e[0] = lg ? v[0] / w : v[0] - w;
    e[1] = lg ? v[0] * w : v[0] + w;
    return e;
  }
  for (size_t i = 1; i < v.size(); ++i)
    e[i] = lg ? std::sqrt(v[i - 1] * v[i]) : 0.5 * (v[i - 1] + v[i]);
  e[0] = lg ? v[0] * v[0] / e[1] : 2 * v[0] - e[1];
  e.back() = lg ? v.back() * v.back() / e[v.size() - 1] : 2 * v.back() - e[v.size() - 1];
  return e;
}

long SweepPlot::cellOf(size_t k, double coord) const {
  const std::vector<double> e = edges(k);
  if (!(coord >= e.front() && coord < e.back())) return -1;
  const auto it = std::upper_bound(e.begin(), e.end(), coord);
  return static_cast<long>(it - e.begin()) - 1;
}

long SweepPlot::pointAt(const QPointF& pixel) const {
  if (!run_ || values_.empty()) return -1;
  QCustomPlot* p = plot();
  if (!p->axisRect()->rect().contains(pixel.toPoint())) return -1;
  const long i0 = cellOf(0, p->xAxis->pixelToCoord(pixel.x()));
  if (i0 < 0) return -1;
  if (values_.size() == 1) return i0;
  const long i1 = cellOf(1, p->yAxis->pixelToCoord(pixel.y()));
  if (i1 < 0) return -1;
  return i0 * static_cast<long>(values_[1].size()) + i1;
}

QPointF SweepPlot::pixelOf(size_t index) const {
  QCustomPlot* p = plot();
  const std::vector<double> v = valuesOf(index);
  if (v.empty()) return {};
  const double x = p->xAxis->coordToPixel(v[0]);
  if (v.size() > 1) return {x, p->yAxis->coordToPixel(v[1])};
  const tune::SweepRow* row = rowOf(index);
  const double y = row ? sweepMetricValue(*row, run_->metric) : std::nan("");
  return {x, std::isfinite(y) ? p->yAxis->coordToPixel(y) : p->axisRect()->center().y()};
}

const tune::SweepRow* SweepPlot::rowOf(size_t index) const {
  if (!run_ || index >= rowIndex_.size() || rowIndex_[index] < 0) return nullptr;
  return &run_->result.rows[static_cast<size_t>(rowIndex_[index])];
}

std::vector<double> SweepPlot::valuesOf(size_t index) const {
  if (values_.empty()) return {};
  const size_t n1 = values_.size() > 1 ? values_[1].size() : 1;
  if (index >= values_[0].size() * n1) return {};
  std::vector<double> v{values_[0][index / n1]};
  if (values_.size() > 1) v.push_back(values_[1][index % n1]);
  return v;
}

QString SweepPlot::pointText(size_t index) const {
  const std::vector<double> v = valuesOf(index);
  QStringList lines;
  for (size_t k = 0; k < v.size(); ++k) {
    const std::string& path = run_->spec.axes[k].path;
    lines << QStringLiteral("%1 = %2 %3").arg(q(path), num(v[k]), q(unitOf(path))).trimmed();
  }
  const tune::SweepRow* row = rowOf(index);
  if (!row) {
    lines << (run_->result.cancelled ? tr("not run (the sweep was cancelled)")
                                     : tr("left out: a cross-field bound refuses this point"));
    return lines.join('\n');
  }
  lines << tr("mode %1").arg(modeLabel(row->mode));
  const Metrics& m = row->result.metrics;
  for (const std::string& name : metricNames()) {
    const double x = metricValue(m, name) * metricDisplayScale(name);
    lines << QStringLiteral("%1 = %2 %3")
                 .arg(metricDisplayLabel(name), std::isfinite(x) ? num(x) : tr("– (not reached)"),
                      metricDisplayUnit(name));
  }
  if (std::isfinite(row->result.max_overload))
    lines << tr("largest speed factor survived = %1").arg(num(row->result.max_overload));
  if (m.diverged) lines << tr("DIVERGED at t = %1 s: %2").arg(num(m.t_diverged), q(m.reason));
  const tune::LimitCycleVerdict& vd = row->result.verdict;
  if (!vd.applicable)
    lines << tr("harmonic balance: not applicable (no LTI loop around the saturation)");
  else if (vd.limit_cycle)
    lines << tr("harmonic balance: limit cycle predicted (ω = %1 rad/s, û/u_max = %2)")
                 .arg(num(vd.w), num(vd.uhat_rel));
  else
    lines << tr("harmonic balance: no limit cycle predicted");
  return lines.join('\n');
}

QString SweepPlot::cursorText(double x, double y) const {
  QCustomPlot* p = plot();
  const long i = pointAt(QPointF(p->xAxis->coordToPixel(x), p->yAxis->coordToPixel(y)));
  if (i < 0) return PlotPanel::cursorText(x, y);
  const tune::SweepRow* row = rowOf(static_cast<size_t>(i));
  const double val = row ? sweepMetricValue(*row, run_->metric) : std::nan("");
  QStringList parts;
  const std::vector<double> v = valuesOf(static_cast<size_t>(i));
  for (size_t k = 0; k < v.size(); ++k)
    parts << QStringLiteral("%1 = %2").arg(q(run_->spec.axes[k].path), num(v[k]));
  parts << (std::isfinite(val)
                ? QStringLiteral("%1 = %2 %3")
                      .arg(metricDisplayLabel(run_->metric), num(val),
                           metricDisplayUnit(run_->metric))
                : (row && row->result.metrics.diverged ? tr("diverged") : tr("no value")));
  return parts.join('\n');
}

bool SweepPlot::flatLabelVisible() const {
  return !flat_->isHidden();
}

QString SweepPlot::flatLabelText() const {
  return flat_->isHidden() ? QString() : flat_->text();
}

QString SweepPlot::colorScaleLabel() const {
  return scale_->visible() ? scale_->axis()->label() : QString();
}

void SweepPlot::rebuild() {
  QCustomPlot* p = plot();
  setScene(PlotScene{});  // drops the items
  p->clearPlottables();
  map_ = nullptr;
  drawn_ = hatched_ = outlined_ = 0;
  values_.clear();
  rowIndex_.clear();
  if (p->plotLayout()->hasElement(0, 1)) {
    p->plotLayout()->take(scale_);
    p->plotLayout()->simplify();
  }
  scale_->setVisible(false);
  flat_->hide();
  if (!run_ || run_->spec.axes.empty()) return;

  const tune::SweepResult& r = run_->result;
  for (const auto& a : run_->spec.axes) values_.push_back(a.values());
  const size_t n1 = values_.size() > 1 ? values_[1].size() : 1;
  rowIndex_.assign(values_[0].size() * n1, -1);
  for (size_t i = 0; i < r.rows.size(); ++i)
    if (r.rows[i].index < rowIndex_.size() && rowIndex_[r.rows[i].index] < 0)
      rowIndex_[r.rows[i].index] = static_cast<long>(i);

  for (int k = 0; k < 2; ++k) {
    QCPAxis* ax = k == 0 ? p->xAxis : p->yAxis;
    const bool lg = static_cast<size_t>(k) < values_.size() && run_->spec.axes[k].log &&
                    (k == 0 || values_.size() > 1);
    ax->setScaleType(lg ? QCPAxis::stLogarithmic : QCPAxis::stLinear);
    if (lg)
      ax->setTicker(QSharedPointer<QCPAxisTickerLog>(new QCPAxisTickerLog));
    else
      ax->setTicker(QSharedPointer<QCPAxisTicker>(new QCPAxisTicker));
  }
  p->xAxis->setLabel(axisTitle(run_->spec.axes[0].path));
  if (values_.size() == 1)
    drawLine();
  else
    drawMap();
  drawCurrent();

  // Flat directions (deliverable 6).
  const std::vector<bool> flat = flatAxes(r);
  QStringList said, why;
  for (size_t k = 0; k < flat.size(); ++k)
    if (flat[k]) {
      said << q(r.paths[k]);
      why << flatDirectionWhy(r.paths[k]);
    }
  if (!said.isEmpty()) {
    flat_->setText(tr("Flat direction: %1 changes no metric of the path across this "
                      "sweep (every finite value but |δ|_max equal to within a relative %2).")
                       .arg(said.join(tr(" and ")))
                       .arg(kFlatTolerance));
    flat_->setToolTip(why.join('\n'));
    flat_->show();
  }
}

void SweepPlot::drawLine() {
  QCustomPlot* p = plot();
  const tune::SweepResult& r = run_->result;
  const std::vector<double>& xs = values_[0];
  const std::vector<double> e = edges(0);
  QVector<double> x, y;
  QColor color = QColor(0x20, 0x50, 0xa0);
  for (size_t i = 0; i < xs.size(); ++i) {
    const tune::SweepRow* row = rowOf(i);
    if (row) color = modeColor(row->mode);
    x << xs[i];
    const double v = row ? sweepMetricValue(*row, run_->metric) : std::nan("");
    y << v;
    if (std::isfinite(v)) ++drawn_;
  }
  QCPGraph* g = p->addGraph();
  g->setData(x, y, true);
  g->setPen(QPen(color, 2));
  g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDisc, color, 6));
  g->setName(metricDisplayLabel(run_->metric));
  p->yAxis->setLabel(metricAxisTitle(run_->metric));

  // Bands over the cells of diverged, limit-cycle and refused points (runs merged).
  const auto band = [&](size_t from, size_t to, const QPen& pen, const QBrush& brush) {
    auto* rect = new QCPItemRect(p);
    rect->topLeft->setTypeY(QCPItemPosition::ptAxisRectRatio);
    rect->bottomRight->setTypeY(QCPItemPosition::ptAxisRectRatio);
    rect->topLeft->setCoords(e[from], 0.0);
    rect->bottomRight->setCoords(e[to], 1.0);
    rect->setPen(pen);
    rect->setBrush(brush);
    rect->setSelectable(false);
    rect->setClipToAxisRect(true);
  };
  const auto runsOf = [&](const std::function<bool(size_t)>& in, const QPen& pen,
                          const QBrush& brush) {
    int count = 0;
    for (size_t i = 0; i < xs.size();) {
      if (!in(i)) {
        ++i;
        continue;
      }
      size_t j = i;
      while (j < xs.size() && in(j)) ++j;
      band(i, j, pen, brush);
      count += static_cast<int>(j - i);
      i = j;
    }
    return count;
  };
  runsOf([&](size_t i) { return !rowOf(i) && !r.cancelled; }, Qt::NoPen, QBrush(kSkipped));
  hatched_ = runsOf([&](size_t i) { return rowOf(i) && rowOf(i)->result.metrics.diverged; },
                    Qt::NoPen, QBrush(kDiverged, Qt::BDiagPattern));
  outlined_ = runsOf([&](size_t i) { return rowOf(i) && rowOf(i)->result.verdict.limit_cycle; },
                     QPen(kLimitCycle, 2, Qt::DashLine), Qt::NoBrush);
}

void SweepPlot::drawMap() {
  QCustomPlot* p = plot();
  const tune::SweepResult& r = run_->result;
  const size_t n0 = values_[0].size(), n1 = values_[1].size();
  const std::vector<double> e0 = edges(0), e1 = edges(1);
  p->yAxis->setLabel(axisTitle(run_->spec.axes[1].path));

  map_ = new QCPColorMap(p->xAxis, p->yAxis);
  map_->data()->setSize(static_cast<int>(n0), static_cast<int>(n1));
  map_->data()->setRange(QCPRange(values_[0].front(), values_[0].back()),
                         QCPRange(values_[1].front(), values_[1].back()));
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < n0; ++i)
    for (size_t j = 0; j < n1; ++j) {
      const tune::SweepRow* row = rowOf(i * n1 + j);
      const double v = row ? sweepMetricValue(*row, run_->metric) : std::nan("");
      map_->data()->setCell(static_cast<int>(i), static_cast<int>(j), v);
      if (std::isfinite(v)) {
        ++drawn_;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  // Viridis (perceptually uniform, readable in grey): low values dark.
  QCPColorGradient grad;
  grad.setColorStops({{0.0, QColor(68, 1, 84)},
                      {0.25, QColor(59, 82, 139)},
                      {0.5, QColor(33, 145, 140)},
                      {0.75, QColor(94, 201, 98)},
                      {1.0, QColor(253, 231, 37)}});
  grad.setNanHandling(QCPColorGradient::nhTransparent);
  map_->setGradient(grad);
  map_->setInterpolate(false);
  map_->setTightBoundary(false);
  p->plotLayout()->addElement(0, 1, scale_);
  scale_->setVisible(true);
  map_->setColorScale(scale_);  // the map takes the scale's gradient: set it there
  scale_->setGradient(grad);
  scale_->axis()->setLabel(metricAxisTitle(run_->metric));
  if (std::isfinite(lo))
    map_->setDataRange(lo < hi ? QCPRange(lo, hi) : QCPRange(lo - 0.5, lo + 0.5));

  const auto cell = [&](size_t i, size_t j, const QPen& pen, const QBrush& brush) {
    auto* rect = new QCPItemRect(p);
    rect->topLeft->setCoords(e0[i], e1[j + 1]);
    rect->bottomRight->setCoords(e0[i + 1], e1[j]);
    rect->setPen(pen);
    rect->setBrush(brush);
    rect->setSelectable(false);
  };
  const auto lc = [&](long i, long j) {
    if (i < 0 || j < 0 || i >= static_cast<long>(n0) || j >= static_cast<long>(n1)) return false;
    const tune::SweepRow* row = rowOf(static_cast<size_t>(i) * n1 + static_cast<size_t>(j));
    return row && row->result.verdict.limit_cycle;
  };
  const QPen outline(kLimitCycle, 2.5);
  const auto edgeLine = [&](double x0, double y0, double x1, double y1) {
    auto* line = new QCPItemLine(p);
    line->start->setCoords(x0, y0);
    line->end->setCoords(x1, y1);
    line->setPen(outline);
    line->setSelectable(false);
  };
  for (size_t i = 0; i < n0; ++i)
    for (size_t j = 0; j < n1; ++j) {
      const tune::SweepRow* row = rowOf(i * n1 + j);
      if (!row) {
        if (!r.cancelled) cell(i, j, Qt::NoPen, QBrush(kSkipped));
        continue;
      }
      if (row->result.metrics.diverged) {
        cell(i, j, Qt::NoPen, QBrush(kDiverged, Qt::BDiagPattern));
        ++hatched_;
      }
      const long li = static_cast<long>(i), lj = static_cast<long>(j);
      if (!lc(li, lj)) continue;
      ++outlined_;
      if (!lc(li - 1, lj)) edgeLine(e0[i], e1[j], e0[i], e1[j + 1]);
      if (!lc(li + 1, lj)) edgeLine(e0[i + 1], e1[j], e0[i + 1], e1[j + 1]);
      if (!lc(li, lj - 1)) edgeLine(e0[i], e1[j], e0[i + 1], e1[j]);
      if (!lc(li, lj + 1)) edgeLine(e0[i], e1[j + 1], e0[i + 1], e1[j + 1]);
    }
}

void SweepPlot::drawCurrent() {
  QCustomPlot* p = plot();
  std::vector<double> cur;
  try {
    for (const auto& a : run_->spec.axes) cur.push_back(getNumber(current_, a.path));
  } catch (const std::exception&) {
    return;
  }
  const QPen pen(QColor(0, 0, 0), 1.5);
  if (cur.size() == 1) {
    auto* line = new QCPItemStraightLine(p);
    line->point1->setCoords(cur[0], 0);
    line->point2->setCoords(cur[0], 1);
    line->setPen(QPen(QColor(0, 0, 0), 1.5, Qt::DotLine));
    line->setSelectable(false);
    return;
  }
  QCPGraph* g = p->addGraph();
  g->setLineStyle(QCPGraph::lsNone);
  g->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCrossCircle, pen, QBrush(Qt::white), 13));
  g->setData(QVector<double>{cur[0]}, QVector<double>{cur[1]});
  g->setName(tr("current set"));
}

void SweepPlot::fitAll() {
  if (!run_ || values_.empty()) {
    plot()->rescaleAxes();
    return;
  }
  QCustomPlot* p = plot();
  const std::vector<double> e0 = edges(0);
  p->xAxis->setRange(e0.front(), e0.back());
  if (values_.size() > 1) {
    const std::vector<double> e1 = edges(1);
    p->yAxis->setRange(e1.front(), e1.back());
    return;
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < values_[0].size(); ++i)
    if (const tune::SweepRow* row = rowOf(i)) {
      const double v = sweepMetricValue(*row, run_->metric);
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  if (!std::isfinite(lo)) {
    p->yAxis->setRange(0, 1);
    return;
  }
  const double pad = hi > lo ? 0.08 * (hi - lo) : std::max(std::abs(lo) * 0.05, 1e-9);
  p->yAxis->setRange(lo - pad, hi + pad);
}

}  // namespace fivebar::ui
