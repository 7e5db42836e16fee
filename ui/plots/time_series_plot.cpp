#include "ui/plots/time_series_plot.h"

#include <qcustomplot.h>
#include <algorithm>
#include <limits>

#include "ui/model/mode_style.h"
#include "ui/plots/pixel_decimation.h"

namespace fivebar::ui {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TimeSeriesPlot::TimeSeriesPlot(QString id, QString title, QStringList valueLabels, QWidget* parent)
    : PlotPanel(std::move(id), std::move(title), parent), valueLabels_(std::move(valueLabels)) {
  setTimeAxis(true);
  buildRects();
  // The decimated runs follow the pixel grid of each layout (view, size, export).
  connect(plot(), &QCustomPlot::afterLayout, this, [this] {
    for (const auto& s : series_) s->update();
  });
  // Before each replot: the short value label where the full one is longer than its rect is
  // high (with the last layout's heights).
  connect(plot(), &QCustomPlot::beforeReplot, this, [this] {
    for (size_t i = 0; i < rects_.size() && static_cast<int>(i) < shortLabels_.size(); ++i) {
      QCPAxis* a = rects_[i]->axis(QCPAxis::atLeft);
      const QString& full = valueLabels_[static_cast<int>(i)];
      const bool fits =
          QFontMetrics(a->labelFont()).horizontalAdvance(full) <= rects_[i]->height() - 4;
      const QString& label = fits ? full : shortLabels_[static_cast<int>(i)];
      if (a->label() != label) a->setLabel(label);
    }
  });
}

TimeSeriesPlot::~TimeSeriesPlot() = default;

void TimeSeriesPlot::buildRects() {
  QCustomPlot* p = plot();
  auto* margins = new QCPMarginGroup(p);
  rects_.clear();
  for (int i = 0; i < valueLabels_.size(); ++i) {
    QCPAxisRect* r = i == 0 ? p->axisRect() : new QCPAxisRect(p);
    if (i > 0) {
      p->plotLayout()->addElement(i, 0, r);
      styleAxisRect(r);
    }
    r->setMarginGroup(QCP::msLeft | QCP::msRight, margins);
    r->axis(QCPAxis::atLeft)->setLabel(valueLabels_[i]);
    r->axis(QCPAxis::atBottom)->setLabel(i + 1 == valueLabels_.size() ? tr("t [s]") : QString());
    r->axis(QCPAxis::atBottom)->setRange(0, 1);
    // Wheel and drag act on time only; the value axis follows the data.
    r->setRangeZoom(Qt::Horizontal);
    r->setRangeDrag(Qt::Horizontal);
    rects_.push_back(r);
  }
  // One time axis: every rect shows the same span.
  for (QCPAxisRect* a : rects_)
    for (QCPAxisRect* b : rects_)
      if (a != b)
        connect(a->axis(QCPAxis::atBottom), qOverload<const QCPRange&>(&QCPAxis::rangeChanged),
                b->axis(QCPAxis::atBottom), qOverload<const QCPRange&>(&QCPAxis::setRange));
  p->plotLayout()->setRowSpacing(4);
  refSeen_.assign(rects_.size(), {kInf, -kInf});
  seen_.assign(rects_.size(), {});
  floor_.assign(rects_.size(), {0.0, 0.0});
  fixed_.assign(rects_.size(), {0.0, 0.0});
  shown_.assign(rects_.size(), true);
  stretch_.assign(rects_.size(), 1.0);
  setLegendOnTop();
}

void TimeSeriesPlot::layoutRects() {
  // The first rect stays (it is the plot's axisRect()); the others are taken out and the shown
  // ones put back below it, in order.
  QCPLayoutGrid* layout = plot()->plotLayout();
  const QList<QCPLayoutElement*> placed = layout->elements(false);
  for (size_t i = 1; i < rects_.size(); ++i)
    if (placed.contains(rects_[i])) layout->take(rects_[i]);
  layout->simplify();
  int last = 0;
  for (size_t i = 0; i < rects_.size(); ++i) {
    rects_[i]->setVisible(shown_[i]);
    if (!shown_[i]) continue;
    int row = 0;
    if (i > 0) {
      row = layout->rowCount();
      layout->addElement(row, 0, rects_[i]);
    } else {
      for (int r = 0; r < layout->rowCount(); ++r)
        if (layout->element(r, 0) == rects_[0]) row = r;
    }
    layout->setRowStretchFactor(row, stretch_[i]);
    last = static_cast<int>(i);
  }
  for (size_t i = 0; i < rects_.size(); ++i)
    rects_[i]
        ->axis(QCPAxis::atBottom)
        ->setLabel(static_cast<int>(i) == last ? tr("t [s]") : QString());
}

void TimeSeriesPlot::setRectShown(int rect, bool shown) {
  if (rect <= 0 || rect >= static_cast<int>(rects_.size())) return;  // the first always shows
  if (shown_[static_cast<size_t>(rect)] == shown) return;
  shown_[static_cast<size_t>(rect)] = shown;
  layoutRects();
}

bool TimeSeriesPlot::rectShown(int rect) const {
  return rect >= 0 && rect < static_cast<int>(shown_.size()) && shown_[static_cast<size_t>(rect)];
}

void TimeSeriesPlot::setRectStretch(int rect, double factor) {
  if (rect < 0 || rect >= static_cast<int>(rects_.size())) return;
  stretch_[static_cast<size_t>(rect)] = factor;
  layoutRects();
}

void TimeSeriesPlot::setFixedValueRange(int rect, double lo, double hi) {
  if (rect >= 0 && rect < static_cast<int>(fixed_.size()))
    fixed_[static_cast<size_t>(rect)] = {lo, hi};
}

void TimeSeriesPlot::addReference(int rect, std::function<double(const fivebar::Reference&)> value,
                                  QString name, bool legend, QPen pen) {
  refs_.push_back({rect, std::move(value), std::move(name), legend, std::move(pen)});
}

void TimeSeriesPlot::setValueFloor(int rect, double lo, double hi) {
  if (rect >= 0 && rect < static_cast<int>(floor_.size()))
    floor_[static_cast<size_t>(rect)] = {lo, hi};
}

int TimeSeriesPlot::focus() const {
  if (scene_.focusLane >= 0) return scene_.focusLane;
  return scene_.lanes.empty() ? -1 : 0;
}

void TimeSeriesPlot::setScene(const PlotScene& scene) {
  PlotPanel::setScene(scene);
  QCustomPlot* p = plot();
  series_.clear();
  p->clearGraphs();
  graphs_.assign(channels_.size(), std::vector<QCPGraph*>(scene.lanes.size(), nullptr));
  refSeen_.assign(rects_.size(), {kInf, -kInf});
  seen_.assign(rects_.size(), std::vector<Extent>(scene.lanes.size(), Extent{kInf, -kInf}));

  // The reference signals first (beneath the lanes).
  if (scene.trajectory) {
    const Trajectory& traj = *scene.trajectory;
    const int n = 1200;
    for (const RefSignal& r : refs_) {
      if (!rectShown(r.rect)) continue;
      QCPAxisRect* rect = rects_[static_cast<size_t>(r.rect)];
      QCPGraph* g = p->addGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
      g->setPen(r.pen.style() == Qt::NoPen ? QPen(referenceColor(), 1.0, Qt::DashLine) : r.pen);
      g->setName(r.name);
      if (!r.legend) g->removeFromLegend();
      QVector<double> k(n + 1), v(n + 1);
      for (int i = 0; i <= n; ++i) {
        const double t = traj.duration() * i / n;
        k[i] = t;
        v[i] = r.value(traj.eval(t));
        auto& s = refSeen_[static_cast<size_t>(r.rect)];
        s.first = std::min(s.first, v[i]);
        s.second = std::max(s.second, v[i]);
      }
      g->setData(k, v, true);
    }
  }
  const int f = focus();
  for (size_t c = 0; c < channels_.size(); ++c) {
    const Channel& ch = channels_[c];
    if (!rectShown(ch.rect)) continue;
    QCPAxisRect* rect = rects_[static_cast<size_t>(ch.rect)];
    for (size_t l = 0; l < scene.lanes.size(); ++l) {
      const PlotLane& lane = scene.lanes[l];
      if (!lane.trace) continue;
      if (ch.focusOnly && static_cast<int>(l) != f) continue;
      if (ch.othersOnly && static_cast<int>(l) == f) continue;
      const QString base = laneName(static_cast<int>(l));
      const QString name = !ch.name.isEmpty()    ? ch.name
                           : ch.suffix.isEmpty() ? base
                                                 : base + " " + ch.suffix;
      QCPGraph* g = addLaneGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft),
                                 static_cast<int>(l), name, ch.laneStyle ? lane.pen : ch.style,
                                 ch.width, ch.legend);
      if (ch.color.isValid()) {
        QPen pen = g->pen();
        pen.setColor(ch.color);
        g->setPen(pen);
      }
      graphs_[c][l] = g;
    }
  }
  // Time axis over the whole scenario.
  const double T = scene.trajectory ? scene.trajectory->duration() : 1.0;
  for (QCPAxisRect* r : rects_)
    r->axis(QCPAxis::atBottom)->setRange(0, scene.live ? std::min(T, kWindow) : T);
}

void TimeSeriesPlot::appendRows(int lane, size_t from, size_t to) {
  if (lane < 0 || lane >= static_cast<int>(scene_.lanes.size())) return;
  const Trace* tr = scene_.lanes[static_cast<size_t>(lane)].trace;
  if (!tr || from >= to) return;
  to = std::min(to, tr->rows.size());
  // A whole run of a finished scene: kept whole here, drawn decimated to the pixel grid.
  const bool whole = !scene_.live && from == 0 && to == tr->rows.size();
  if (whole) {
    // Row by row, every channel at once: a run's rows are 240 bytes apart, so a pass per
    // channel read every row's cache line again (26 passes over 1.2 MB per study).
    std::vector<size_t> cs;
    for (size_t c = 0; c < channels_.size(); ++c)
      if (graphs_[c][static_cast<size_t>(lane)]) cs.push_back(c);
    auto keys = std::make_shared<std::vector<double>>(to);  // the times, shared by the series
    std::vector<std::vector<double>> values(cs.size(), std::vector<double>(to));
    for (size_t i = 0; i < to; ++i) {
      const Trace::Row& row = tr->rows[i];
      (*keys)[i] = row[kT];
      for (size_t j = 0; j < cs.size(); ++j) values[j][i] = channels_[cs[j]].value(row);
    }
    for (size_t j = 0; j < cs.size(); ++j) {
      const size_t c = cs[j];
      QCPGraph* g = graphs_[c][static_cast<size_t>(lane)];
      if (channels_[c].extent) {
        // In registers (through the reference, each sample was a load and a store).
        auto& s = seen_[static_cast<size_t>(channels_[c].rect)][static_cast<size_t>(lane)];
        double lo = s.first, hi = s.second;
        for (const double val : values[j])
          if (std::isfinite(val)) {
            lo = std::min(lo, val);
            hi = std::max(hi, val);
          }
        s = {lo, hi};
      }
      g->data()->clear();
      series_.push_back(std::make_unique<DecimatedSeries>(g, keys, std::move(values[j])));
      series_.back()->update();  // at the current grid; again after a layout that moves it
    }
    return;
  }
  QVector<double> k, v;
  k.reserve(static_cast<int>(to - from));
  v.reserve(static_cast<int>(to - from));
  for (size_t c = 0; c < channels_.size(); ++c) {
    QCPGraph* g = graphs_[c][static_cast<size_t>(lane)];
    if (!g) continue;
    k.clear();
    v.clear();
    auto& s = seen_[static_cast<size_t>(channels_[c].rect)][static_cast<size_t>(lane)];
    const bool extent = channels_[c].extent;
    for (size_t i = from; i < to; ++i) {
      const Trace::Row& row = tr->rows[i];
      const double val = channels_[c].value(row);
      k.push_back(row[kT]);
      v.push_back(val);
      if (extent && std::isfinite(val)) {
        s.first = std::min(s.first, val);
        s.second = std::max(s.second, val);
      }
    }
    g->addData(k, v, true);
  }
}

void TimeSeriesPlot::laneFinished(int lane) {
  // A diverged lane says so in the legend (and no longer decides the value range).
  if (lane < 0 || lane >= static_cast<int>(scene_.lanes.size())) return;
  for (size_t c = 0; c < channels_.size(); ++c)
    if (QCPGraph* g = graphs_[c][static_cast<size_t>(lane)]; g && channels_[c].name.isEmpty()) {
      const QString base = laneName(lane);
      g->setName(channels_[c].suffix.isEmpty() ? base : base + " " + channels_[c].suffix);
    }
}

TimeSeriesPlot::Extent TimeSeriesPlot::extent(size_t rect) const {
  Extent e = refSeen_[rect];
  const std::vector<bool> fit = lanesToFit();
  const auto diverged = [this](size_t l) {
    return scene_.lanes[l].finished && scene_.lanes[l].metrics.diverged;
  };
  for (size_t l = 0; l < seen_[rect].size() && l < fit.size(); ++l)
    if (fit[l] && !diverged(l))
      e = {std::min(e.first, seen_[rect][l].first), std::max(e.second, seen_[rect][l].second)};
  e = {std::min(e.first, floor_[rect].first), std::max(e.second, floor_[rect].second)};
  // A diverged lane is fitted too, but its last excursion may be far larger than every other
  // curve: it widens the axis by at most kDivergedSpan times their span, the rest is clipped.
  const double span = e.first < e.second ? e.second - e.first : HUGE_VAL;
  for (size_t l = 0; l < seen_[rect].size() && l < fit.size(); ++l)
    if (fit[l] && diverged(l))
      e = {std::min(e.first, std::max(seen_[rect][l].first, e.first - kDivergedSpan * span)),
           std::max(e.second, std::min(seen_[rect][l].second, e.second + kDivergedSpan * span))};
  if (!(e.first < e.second)) e = {-1, 1};
  return e;
}

TimeSeriesPlot::Extent TimeSeriesPlot::valueRange(size_t rect, double pad) const {
  if (fixed_[rect].first < fixed_[rect].second) return fixed_[rect];
  const Extent e = extent(rect);
  const double d = pad * (e.second - e.first);
  return {e.first - d, e.second + d};
}

void TimeSeriesPlot::followTime(double t) {
  const double T = scene_.trajectory ? scene_.trajectory->duration() : t;
  const double w = std::min(kWindow, std::max(T, 1e-3));
  const double hi = std::max(w, t);
  for (QCPAxisRect* r : rects_) r->axis(QCPAxis::atBottom)->setRange(hi - w, hi);
  for (size_t i = 0; i < rects_.size(); ++i) {
    const Extent e = valueRange(i, 0.08);
    rects_[i]->axis(QCPAxis::atLeft)->setRange(e.first, e.second);
  }
}

void TimeSeriesPlot::fitAll() {
  double T = scene_.trajectory ? scene_.trajectory->duration() : 0.0;
  for (const auto& l : scene_.lanes)
    if (l.trace && !l.trace->rows.empty()) T = std::max(T, l.trace->rows.back()[kT]);
  if (!(T > 0)) T = 1;
  for (QCPAxisRect* r : rects_) r->axis(QCPAxis::atBottom)->setRange(0, T);
  for (size_t i = 0; i < rects_.size(); ++i) {
    const Extent e = valueRange(i, 0.06);
    rects_[i]->axis(QCPAxis::atLeft)->setRange(e.first, e.second);
  }
}

}  // namespace fivebar::ui
