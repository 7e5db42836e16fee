#include "ui/plots/plot_panel.h"

#include <qcustomplot.h>
#include <QBuffer>
#include <QFileDialog>
#include <QFileInfo>
#include <QFontDatabase>
#include <QHBoxLayout>
#include <QMenu>
#include <QMessageBox>
#include <QPageLayout>
#include <QPageSize>
#include <QPdfWriter>
#include <QSvgGenerator>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>
#include <functional>

#include "ui/atomic_save.h"
#include "ui/lesson/theory.h"
#include "ui/model/divergence.h"
#include "ui/plots/cached_legend_item.h"

namespace fivebar::ui {
namespace {

// The cursor lives on QCustomPlot's topmost buffered layer, so that moving it replots only that
// layer, and a full replot composes two buffers, not four.
constexpr const char* kCursorLayer = "overlay";

QString formatValue(double v) {
  if (!std::isfinite(v)) return QStringLiteral("—");
  const double a = std::abs(v);
  if (a != 0 && (a < 1e-3 || a >= 1e5)) return QString::number(v, 'e', 3);
  return QString::number(v, 'f', a < 1 ? 4 : (a < 100 ? 3 : 1));
}

/// A paint buffer that knows what it holds. QCustomPlot's own clears every buffer to
/// transparent at each replot and, at each paint, fills the widget with the background and
/// blends every buffer over it: with the cursor's layer buffered on top (and the workspace's
/// moving parts), that is two or three full-size fills and blends per plot and replot. This one
/// fills the lowest buffer with the plot's background and copies it at the paint, and neither
/// clears nor draws a buffer whose layers hold nothing visible (the cursor's, at rest).
class StudioPaintBuffer final : public QCPPaintBufferPixmap {
 public:
  /// `background` valid: the lowest buffer, filled with it (opaque). `holdsSomething`: whether
  /// the buffer's layers will draw anything (asked at each clear).
  StudioPaintBuffer(const QSize& size, double dpr, QColor background,
                    std::function<bool()> holdsSomething)
      : QCPPaintBufferPixmap(size, dpr),
        background_(background),
        holdsSomething_(std::move(holdsSomething)) {}

  bool opaque() const { return background_.isValid(); }
  QColor background() const { return background_; }
  bool empty() const { return empty_; }

  void clear(const QColor& color) override {
    empty_ = !opaque() && holdsSomething_ && !holdsSomething_();
    if (!empty_) mBuffer.fill(opaque() ? background_ : color);
  }
  void draw(QCPPainter* painter) const override {
    if (empty_ || !painter || !painter->isActive()) return;
    if (!opaque()) {
      painter->drawPixmap(0, 0, mBuffer);
      return;
    }
    painter->save();
    painter->setCompositionMode(QPainter::CompositionMode_Source);  // a copy, not a blend
    painter->drawPixmap(0, 0, mBuffer);
    painter->restore();
  }

 private:
  QColor background_;
  std::function<bool()> holdsSomething_;
  bool empty_ = false;
};

/// The plot widget, with StudioPaintBuffer buffers, telling when a paint has put its buffers
/// on the screen.
class PaintedPlot : public QCustomPlot {
 public:
  explicit PaintedPlot(QWidget* parent) : QCustomPlot(parent) {
    // Before setupPaintBuffers (in replot, after this signal), which then lays the layers
    // onto these buffers; a buffer QCustomPlot adds is replaced at the next replot.
    connect(this, &QCustomPlot::beforeReplot, this, [this] { useStudioBuffers(); });
  }
  std::function<void()> painted;
  /// Buffers drawn by the last paint (tests).
  int buffersDrawn() const { return buffersDrawn_; }

 protected:
  void paintEvent(QPaintEvent* event) override {
    const auto* first = mPaintBuffers.isEmpty()
                            ? nullptr
                            : dynamic_cast<const StudioPaintBuffer*>(mPaintBuffers.first().data());
    buffersDrawn_ = 0;
    for (const auto& b : mPaintBuffers) {
      const auto* s = dynamic_cast<const StudioPaintBuffer*>(b.data());
      buffersDrawn_ += s && s->empty() ? 0 : 1;
    }
    if (first && first->opaque() && mBackgroundPixmap.isNull() &&
        qFuzzyCompare(mBufferDevicePixelRatio, devicePixelRatioF())) {
      // As QCustomPlot::paintEvent, without the background beneath the opaque lowest buffer.
      QCPPainter painter(this);
      if (painter.isActive())
        for (const auto& b : mPaintBuffers) b->draw(&painter);
    } else {
      QCustomPlot::paintEvent(event);  // also when the device pixel ratio changed
    }
    if (painted) painted();
  }

 private:
  /// Whether a layer drawing into buffer `buffer` holds something visible. The layers are laid
  /// onto the buffers as QCustomPlot::setupPaintBuffers does: the logical layers share the
  /// buffer below them, a buffered layer has its own.
  bool bufferHoldsSomething(int buffer) const {
    int b = 0;  // the buffer of layer i
    for (int i = 0; i < layerCount() && b <= buffer; ++i) {
      const QCPLayer* l = layer(i);
      const bool own = l->mode() == QCPLayer::lmBuffered;
      if (own) ++b;
      if (b == buffer && l->visible())
        for (QCPLayerable* child : l->children()) {
          // The selection rectangle (on the top layer) draws only while it is dragged.
          if (const auto* sr = qobject_cast<const QCPSelectionRect*>(child); sr && !sr->isActive())
            continue;
          if (child->realVisibility()) return true;
        }
      if (own && i + 1 < layerCount() && layer(i + 1)->mode() == QCPLayer::lmLogical) ++b;
    }
    return false;
  }

  void useStudioBuffers() {
    const QColor bg = mBackgroundBrush.style() == Qt::SolidPattern &&
                              mBackgroundBrush.color().alpha() == 255 && mBackgroundPixmap.isNull()
                          ? mBackgroundBrush.color()
                          : QColor();
    for (int i = 0; i < mPaintBuffers.size(); ++i) {
      const auto* s = dynamic_cast<const StudioPaintBuffer*>(mPaintBuffers[i].data());
      if (s && s->background() == (i == 0 ? bg : QColor())) continue;
      const QSize size = mPaintBuffers[i]->size();
      const double dpr = mPaintBuffers[i]->devicePixelRatio();
      mPaintBuffers[i] = QSharedPointer<QCPAbstractPaintBuffer>(new StudioPaintBuffer(
          size, dpr, i == 0 ? bg : QColor(), [this, i] { return bufferHoldsSomething(i); }));
    }
  }

  int buffersDrawn_ = 0;
};

}  // namespace

PlotPanel::PlotPanel(QString id, QString title, QWidget* parent)
    : QWidget(parent), id_(std::move(id)), title_(std::move(title)) {
  setObjectName("plot_" + id_);
  auto* box = new QVBoxLayout(this);
  box->setContentsMargins(2, 2, 2, 2);
  box->setSpacing(2);
  header_ = new QHBoxLayout;
  header_->setContentsMargins(4, 0, 2, 0);
  header_->setSpacing(6);
  header_->addStretch(1);

  auto* fit = new QToolButton(this);
  fit->setText(tr("Fit"));
  fit->setToolTip(tr("Fit the view to the data (or double-click the plot)"));
  fit->setAutoRaise(true);
  connect(fit, &QToolButton::clicked, this, [this] {
    autoFit_ = true;
    fitAll();
    redraw();
  });
  header_->addWidget(fit);

  auto* exp = new QToolButton(this);
  exp->setText(tr("Export"));
  exp->setToolTip(tr("Save this plot as PNG, PDF or SVG"));
  exp->setAutoRaise(true);
  exp->setPopupMode(QToolButton::InstantPopup);
  auto* menu = new QMenu(exp);
  for (const QString& fmt : {QStringLiteral("png"), QStringLiteral("pdf"), QStringLiteral("svg")}) {
    menu->addAction(fmt.toUpper() + QStringLiteral("…"), this, [this, fmt] {
      const QString path =
          QFileDialog::getSaveFileName(this, tr("Export %1").arg(title_), id_ + "." + fmt,
                                       tr("%1 files (*.%2)").arg(fmt.toUpper(), fmt));
      if (path.isEmpty()) return;
      QString err;
      if (!exportImage(path, &err)) QMessageBox::warning(this, tr("Export failed"), err);
    });
  }
  exp->setMenu(menu);
  header_->addWidget(exp);

  // The theory pane (issue #16): what the plot shows, its equation, how to read it.
  auto* theory = new QToolButton(this);
  theory->setObjectName("theory_button");
  theory->setText(QStringLiteral("?"));
  theory->setToolTip(
      tr("About this plot: what it shows, its equation in the paper, how to read it"));
  theory->setAutoRaise(true);
  connect(theory, &QToolButton::clicked, this, [this] { showTheory(this); });
  header_->addWidget(theory);
  box->addLayout(header_);

  auto* painted = new PaintedPlot(this);
  painted->painted = [this] {
    if (!awaitingPaint_) return;
    awaitingPaint_ = false;
    ++drawn_;
    emit drawnOnScreen();
  };
  plot_ = painted;
  plot_->setObjectName("customplot_" + id_);
  plot_->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom | QCP::iSelectLegend);
  plot_->setNoAntialiasingOnDrag(true);
  plot_->setAntialiasedElements(QCP::aePlottables | QCP::aeItems | QCP::aeLegendItems);
  plot_->setPlottingHint(QCP::phCacheLabels, true);
  // A replot schedules the widget's paint (update) instead of painting at once (QCustomPlot's
  // default): the plots replotted in one pass of the event loop reach the screen in one paint
  // and one flush of the window, not one each.
  plot_->setPlottingHint(QCP::phImmediateRefresh, false);
  plot_->setMinimumSize(220, 120);
  // The plot paints every pixel itself: no background to paint beneath it at each replot.
  plot_->setAttribute(Qt::WA_OpaquePaintEvent);
  box->addWidget(plot_, 1);

  styleAxisRect(plot_->axisRect());
  plot_->legend->setVisible(true);
  plot_->legend->setFont(QFont(font().family(), kLegendPt));
  plot_->legend->setBrush(QColor(255, 255, 255, 225));
  plot_->legend->setBorderPen(QPen(QColor(190, 190, 190)));
  plot_->legend->setRowSpacing(0);
  plot_->legend->setIconSize(22, 10);
  plot_->legend->setSelectableParts(QCPLegend::spItems);
  plot_->axisRect()->insetLayout()->setInsetAlignment(0, Qt::AlignTop | Qt::AlignRight);

  plot_->installEventFilter(this);
  connect(plot_, &QCustomPlot::mouseMove, this, &PlotPanel::onMouseMove);
  connect(plot_, &QCustomPlot::mouseDoubleClick, this, [this](QMouseEvent*) {
    autoFit_ = true;
    fitAll();
    redraw();
  });
  connect(plot_, &QCustomPlot::beforeReplot, this, [this] { awaitingPaint_ = true; });
  connect(plot_, &QCustomPlot::afterReplot, this, [this] { ++replots_; });
  connect(plot_, &QCustomPlot::afterLayout, this, [this] {
    if (!equalRect_) return;
    if (autoFit_)
      fitAll();
    else
      keepEqual(equalRect_);
  });
  // A click on a legend entry hides or shows its curve.
  connect(plot_, &QCustomPlot::legendClick, this,
          [this](QCPLegend*, QCPAbstractLegendItem* item, QMouseEvent*) {
            auto* pli = qobject_cast<QCPPlottableLegendItem*>(item);
            if (!pli) return;
            QCPAbstractPlottable* pl = pli->plottable();
            pl->setVisible(!pl->visible());
            pli->setTextColor(pl->visible() ? Qt::black : QColor(170, 170, 170));
            pli->setSelected(false);
            redraw();
          });
}

PlotPanel::~PlotPanel() = default;

int PlotPanel::buffersDrawn() const {
  return static_cast<const PaintedPlot*>(plot_)->buffersDrawn();
}

void PlotPanel::styleAxisRect(QCPAxisRect* rect) const {
  const QFont tickFont(font().family(), kTickLabelPt);
  const QFont labelFont(font().family(), kAxisLabelPt);
  for (QCPAxis* a : rect->axes()) {
    a->setTickLabelFont(tickFont);
    a->setLabelFont(labelFont);
    a->setBasePen(QPen(QColor(90, 90, 90)));
    a->setTickPen(QPen(QColor(90, 90, 90)));
    a->setSubTickPen(QPen(QColor(120, 120, 120)));
    a->grid()->setPen(QPen(QColor(225, 225, 225), 1, Qt::SolidLine));
    a->grid()->setSubGridPen(QPen(QColor(242, 242, 242), 1, Qt::SolidLine));
    a->grid()->setSubGridVisible(false);
    a->grid()->setZeroLinePen(QPen(QColor(185, 185, 185), 1));
    a->setLabelPadding(3);
  }
  rect->setRangeDrag(Qt::Horizontal | Qt::Vertical);
  rect->setRangeZoom(Qt::Horizontal | Qt::Vertical);
}

bool PlotPanel::setFontScale(double scale) {
  const auto scaled = [scale](const QFont& f, int pt) { return withPointSize(f, pt * scale); };
  if (std::abs(plot_->legend->font().pointSizeF() - kLegendPt * scale) < 0.01) return false;
  for (QCPAxisRect* rect : plot_->axisRects())
    for (QCPAxis* a : rect->axes()) {
      a->setTickLabelFont(scaled(a->tickLabelFont(), kTickLabelPt));
      a->setLabelFont(scaled(a->labelFont(), kAxisLabelPt));
    }
  plot_->legend->setFont(scaled(plot_->legend->font(), kLegendPt));  // and its entries'
  legendDirty_ = true;
  updateLegendWrap();
  return true;
}

QPen PlotPanel::lanePen(int lane, double width) const {
  const PlotLane& l = scene_.lanes.at(static_cast<size_t>(lane));
  QPen pen(l.color, width, l.pen);
  pen.setCapStyle(Qt::FlatCap);
  return pen;
}

QCPGraph* PlotPanel::addLaneGraph(QCPAxis* key, QCPAxis* value, int lane, const QString& name,
                                  Qt::PenStyle style, double width, bool legend) {
  QCPGraph* g = plot_->addGraph(key, value);
  QPen pen = lanePen(lane, width);
  pen.setStyle(style);
  g->setPen(pen);
  g->setName(name);
  g->setAdaptiveSampling(true);
  if (!legend) g->removeFromLegend();
  return g;
}

void PlotPanel::setScene(const PlotScene& scene) {
  scene_ = scene;
  legendDirty_ = true;
  for (int i = plot_->itemCount() - 1; i >= 0; --i) {
    QCPAbstractItem* item = plot_->item(i);
    if (std::find(keptItems_.begin(), keptItems_.end(), item) == keptItems_.end())
      plot_->removeItem(item);
  }
  cursorLines_.clear();
  cursorTexts_.clear();
  tracers_.clear();
  pointText_ = nullptr;
}

void PlotPanel::finishLane(int lane, const Metrics& metrics) {
  if (lane < 0 || lane >= static_cast<int>(scene_.lanes.size())) return;
  legendDirty_ = true;  // names may change ("diverged")
  scene_.lanes[static_cast<size_t>(lane)].finished = true;
  scene_.lanes[static_cast<size_t>(lane)].metrics = metrics;
  laneFinished(lane);
}

void PlotPanel::setLegendOnTop() {
  QCPLegend* lg = plot_->legend;
  if (plot_->axisRect()->insetLayout()->take(lg)) plot_->axisRect()->insetLayout()->simplify();
  // A row of its own: the legend packed left, an empty element taking the rest of the width.
  auto* row = new QCPLayoutGrid;
  plot_->plotLayout()->insertRow(0);
  plot_->plotLayout()->addElement(0, 0, row);
  plot_->plotLayout()->setRowStretchFactor(0, 0.001);
  row->setMargins(QMargins(0, 0, 0, 0));
  row->addElement(0, 0, lg);
  row->addElement(0, 1, new QCPLayoutElement(plot_));
  row->setColumnStretchFactor(0, 0.001);
  row->setColumnStretchFactor(1, 1.0);
  lg->setFillOrder(QCPLegend::foColumnsFirst);
  lg->setBorderPen(Qt::NoPen);
  lg->setBrush(Qt::NoBrush);
  lg->setMargins(QMargins(6, 2, 6, 0));
  lg->setColumnSpacing(12);
  legendOnTop_ = true;
}

void PlotPanel::updateLegendWrap() {
  useCachedLegendItems(plot_->legend);  // the new entries measure their text once
  // Measuring the entries lays out their text: only after a resize or new entries.
  if (!legendOnTop_ || (plot_->width() == legendWidth_ &&
                        plot_->legend->itemCount() == legendItems_ && !legendDirty_))
    return;
  legendWidth_ = plot_->width();
  legendItems_ = plot_->legend->itemCount();
  legendDirty_ = false;
  QCPLegend* lg = plot_->legend;
  std::vector<int> widths;
  for (int i = 0; i < lg->itemCount(); ++i)
    if (QCPAbstractLegendItem* item = lg->item(i))
      widths.push_back(item->minimumOuterSizeHint().width());
  if (widths.empty()) return;
  // The most columns whose widest entries still fit side by side.
  const int avail = plot_->width() - lg->margins().left() - lg->margins().right() - 8;
  int wrap = 1;
  for (int k = static_cast<int>(widths.size()); k > 1; --k) {
    std::vector<int> col(static_cast<size_t>(k), 0);
    for (size_t i = 0; i < widths.size(); ++i)
      col[i % static_cast<size_t>(k)] = std::max(col[i % static_cast<size_t>(k)], widths[i]);
    int total = (k - 1) * lg->columnSpacing();
    for (int c : col) total += c;
    if (total <= avail) {
      wrap = k;
      break;
    }
  }
  if (wrap != lg->wrap()) {
    lg->setWrap(wrap);
    lg->setFillOrder(QCPLegend::foColumnsFirst, true);
  }
}

QString PlotPanel::laneName(int lane) const {
  const PlotLane& l = scene_.lanes.at(static_cast<size_t>(lane));
  return l.finished && l.metrics.diverged
             ? tr("%1\n(%2)").arg(l.label, divergenceLabel(l.metrics))  // why it stopped
             : l.label;
}

std::vector<bool> PlotPanel::lanesToFit() const {
  std::vector<bool> fit(scene_.lanes.size(), false);
  bool any = false;
  for (size_t l = 0; l < scene_.lanes.size(); ++l) {
    const PlotLane& pl = scene_.lanes[l];
    fit[l] = pl.trace != nullptr;  // every lane, a diverged one too (up to where it stopped)
    any = any || fit[l];
  }
  if (!any)
    for (size_t l = 0; l < scene_.lanes.size(); ++l) fit[l] = scene_.lanes[l].trace != nullptr;
  return fit;
}

void PlotPanel::redraw() {
  updateLegendWrap();
  if (!isVisible()) {
    dirty_ = true;
    return;
  }
  dirty_ = false;
  plot_->replot(QCustomPlot::rpQueuedReplot);
}

void PlotPanel::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  if (dirty_) redraw();
}

void PlotPanel::redrawNow() {
  updateLegendWrap();
  dirty_ = false;
  plot_->replot(QCustomPlot::rpImmediateRefresh);
}

long PlotPanel::rowAt(int lane, double t) const {
  if (lane < 0 || lane >= static_cast<int>(scene_.lanes.size())) return -1;
  const Trace* tr = scene_.lanes[static_cast<size_t>(lane)].trace;
  if (!tr || tr->rows.empty()) return -1;
  const auto& rows = tr->rows;
  const double Ts = rows.size() > 1 ? rows[1][kT] - rows[0][kT] : 1.0;
  const long n = static_cast<long>(rows.size());
  const double span = rows.back()[kT] - rows.front()[kT];
  if (std::abs(span - static_cast<double>(n - 1) * Ts) <= 1e-6 * std::max(Ts, span)) {
    // One row per sample: the row is at its sample's index.
    const long i = std::lround((t - rows[0][kT]) / Ts);
    return std::clamp(i, 0L, n - 1);
  }
  // A trace decimated for drawing (or with gaps): the nearest row by time.
  const auto it = std::lower_bound(rows.begin(), rows.end(), t,
                                   [](const Trace::Row& r, double v) { return r[kT] < v; });
  long i = static_cast<long>(it - rows.begin());
  if (i >= n) return n - 1;
  if (i > 0 && t - rows[static_cast<size_t>(i - 1)][kT] < rows[static_cast<size_t>(i)][kT] - t) --i;
  return i;
}

std::vector<Vec2> PlotPanel::simplified(const std::vector<Vec2>& line, double tolerance) {
  if (line.size() < 3) return line;
  std::vector<char> keep(line.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<size_t, size_t>> stack{{0, line.size() - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    const Vec2 d = line[b] - line[a];
    const double len = d.norm();
    double worst = -1;
    size_t at = a;
    if (len > 0) {
      // The farthest from the chord: the largest cross product (divided by the chord's length
      // once, not at every point).
      for (size_t i = a + 1; i < b; ++i) {
        const Vec2 r = line[i] - line[a];
        const double cross = std::abs(d.x() * r.y() - d.y() * r.x());
        if (cross > worst) {
          worst = cross;
          at = i;
        }
      }
      if (at != a) worst /= len;
    } else {
      for (size_t i = a + 1; i < b; ++i) {
        const double dist = (line[i] - line[a]).norm();
        if (dist > worst) {
          worst = dist;
          at = i;
        }
      }
    }
    if (worst > tolerance) {
      keep[at] = 1;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  }
  std::vector<Vec2> out;
  for (size_t i = 0; i < line.size(); ++i)
    if (keep[i]) out.push_back(line[i]);
  return out;
}

void PlotPanel::fitEqual(QCPAxisRect* rect, double x0, double x1, double y0, double y1) {
  QCPAxis* xa = rect->axis(QCPAxis::atBottom);
  QCPAxis* ya = rect->axis(QCPAxis::atLeft);
  const double w = std::max(1, rect->width()), h = std::max(1, rect->height());
  const double s = std::max((x1 - x0) / w, (y1 - y0) / h);
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  xa->setRange(cx - 0.5 * s * w, cx + 0.5 * s * w);
  ya->setRange(cy - 0.5 * s * h, cy + 0.5 * s * h);
  equalRect_ = rect;
}

void PlotPanel::keepEqual(QCPAxisRect* rect) {
  QCPAxis* xa = rect->axis(QCPAxis::atBottom);
  QCPAxis* ya = rect->axis(QCPAxis::atLeft);
  if (rect->width() <= 1 || rect->height() <= 1) return;
  ya->setScaleRatio(xa, 1.0);
}

QString PlotPanel::axisUnit(QCPAxis* axis) const {
  const QString l = axis->label();
  const int a = l.lastIndexOf('['), b = l.lastIndexOf(']');
  return (a >= 0 && b > a) ? l.mid(a + 1, b - a - 1) : QString();
}

QString PlotPanel::cursorText(double x, double y) const {
  QCPAxisRect* r = plot_->axisRect();
  const QString ux = axisUnit(r->axis(QCPAxis::atBottom)), uy = axisUnit(r->axis(QCPAxis::atLeft));
  return QStringLiteral("x = %1 %2\ny = %3 %4").arg(formatValue(x), ux, formatValue(y), uy);
}

bool PlotPanel::eventFilter(QObject* watched, QEvent* event) {
  if (watched == plot_) {
    if (event->type() == QEvent::Leave) onLeave();
    if (event->type() == QEvent::Resize) updateLegendWrap();
    if (event->type() == QEvent::Wheel || event->type() == QEvent::MouseButtonPress)
      autoFit_ = false;
  }
  return QWidget::eventFilter(watched, event);
}

void PlotPanel::onMouseMove(QMouseEvent* event) {
  if (event->buttons() != Qt::NoButton) return;  // dragging
  QCPAxisRect* rect = plot_->axisRectAt(event->position());
  if (!rect) {
    onLeave();
    return;
  }
  const double x = rect->axis(QCPAxis::atBottom)->pixelToCoord(event->position().x());
  if (timeAxis_) {
    setCursorTime(x);
    emit timeHovered(x);
    return;
  }
  const double y = rect->axis(QCPAxis::atLeft)->pixelToCoord(event->position().y());
  if (!pointText_) {
    pointText_ = new QCPItemText(plot_);
    pointText_->setLayer(kCursorLayer);
    pointText_->setPositionAlignment(Qt::AlignLeft | Qt::AlignTop);
    pointText_->position->setType(QCPItemPosition::ptAxisRectRatio);
    pointText_->setTextAlignment(Qt::AlignLeft);
    pointText_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    pointText_->setBrush(QColor(255, 255, 255, 230));
    pointText_->setPen(QPen(QColor(180, 180, 180)));
    pointText_->setPadding(QMargins(4, 2, 4, 2));
  }
  pointText_->position->setAxisRect(rect);
  pointText_->setClipAxisRect(rect);
  pointText_->position->setCoords(0.01, 0.015);
  pointText_->setText(cursorText(x, y));
  pointText_->setVisible(true);
  plot_->layer(kCursorLayer)->replot();
}

void PlotPanel::onLeave() {
  hideCursor();
  if (timeAxis_) emit timeHovered(nan());
}

void PlotPanel::setCursorTime(double t) {
  if (!timeAxis_) return;
  if (!std::isfinite(t)) {
    hideCursor();
    return;
  }
  showTimeCursor(t);
}

void PlotPanel::hideCursor() {
  for (auto* l : cursorLines_) l->setVisible(false);
  for (auto* t : cursorTexts_) t->setVisible(false);
  for (auto* t : tracers_) t->setVisible(false);
  if (pointText_) pointText_->setVisible(false);
  plot_->layer(kCursorLayer)->replot();
}

void PlotPanel::showTimeCursor(double t) {
  const QList<QCPAxisRect*> rects = plot_->axisRects();
  const QFont mono = QFontDatabase::systemFont(QFontDatabase::FixedFont);
  while (cursorLines_.size() < static_cast<size_t>(rects.size())) {
    auto* line = new QCPItemStraightLine(plot_);
    line->setLayer(kCursorLayer);
    line->setPen(QPen(QColor(60, 60, 60, 160), 1, Qt::DotLine));
    cursorLines_.push_back(line);
    auto* text = new QCPItemText(plot_);
    text->setLayer(kCursorLayer);
    text->setPositionAlignment(Qt::AlignLeft | Qt::AlignTop);
    text->position->setType(QCPItemPosition::ptAxisRectRatio);
    text->setTextAlignment(Qt::AlignLeft);
    text->setFont(mono);
    text->setBrush(QColor(255, 255, 255, 230));
    text->setPen(QPen(QColor(180, 180, 180)));
    text->setPadding(QMargins(4, 2, 4, 2));
    cursorTexts_.push_back(text);
  }
  QList<QCPGraph*> graphs;
  for (int i = 0; i < plot_->graphCount(); ++i) graphs << plot_->graph(i);
  while (tracers_.size() < static_cast<size_t>(graphs.size())) {
    auto* tr = new QCPItemTracer(plot_);
    tr->setLayer(kCursorLayer);
    tr->setStyle(QCPItemTracer::tsCircle);
    tr->setSize(6);
    tr->setInterpolating(false);
    tracers_.push_back(tr);
  }
  for (auto* tr : tracers_) tr->setVisible(false);
  for (int r = 0; r < rects.size(); ++r) {
    QCPAxisRect* rect = rects[r];
    QCPAxis* xa = rect->axis(QCPAxis::atBottom);
    QCPItemStraightLine* line = cursorLines_[static_cast<size_t>(r)];
    line->point1->setAxes(xa, rect->axis(QCPAxis::atLeft));
    line->point2->setAxes(xa, rect->axis(QCPAxis::atLeft));
    line->point1->setCoords(t, 0);
    line->point2->setCoords(t, 1);
    line->setClipAxisRect(rect);
    line->setVisible(true);
    QStringList lines{QStringLiteral("t = %1 s").arg(t, 0, 'f', 4)};
    for (int g = 0; g < graphs.size(); ++g) {
      QCPGraph* graph = graphs[g];
      if (graph->keyAxis() != xa || !graph->visible() || graph->property("nocursor").toBool())
        continue;
      if (graph->data()->isEmpty()) continue;
      auto it = graph->data()->findBegin(t, false);
      if (it == graph->data()->constEnd()) --it;
      if (std::abs(it->key - t) > 0.02 * std::max(1e-9, xa->range().size())) continue;
      QCPItemTracer* tr = tracers_[static_cast<size_t>(g)];
      tr->setGraph(graph);
      tr->setGraphKey(it->key);
      tr->setPen(QPen(graph->pen().color(), 1.5));
      tr->setBrush(Qt::white);
      tr->setClipAxisRect(rect);
      tr->setVisible(true);
      // One line per curve: the first line of its name (a diverged lane's legend name says
      // why on a second line, which split the readout's columns).
      lines << QStringLiteral("%1 %2 %3")
                   .arg(graph->name().section(QLatin1Char('\n'), 0, 0).left(18), -18)
                   .arg(formatValue(it->value), 9)
                   .arg(axisUnit(graph->valueAxis()));
    }
    QCPItemText* text = cursorTexts_[static_cast<size_t>(r)];
    text->position->setAxisRect(rect);
    text->setClipAxisRect(rect);
    text->position->setCoords(0.01, 0.02);
    text->setText(lines.join('\n'));
    text->setVisible(lines.size() > 1);
  }
  plot_->layer(kCursorLayer)->replot();
}

bool PlotPanel::exportImage(const QString& path, QString* error, QSize size) {
  const QString suffix = QFileInfo(path).suffix().toLower();
  const int w = size.isValid() ? size.width() : std::max(plot_->width(), 640);
  const int h = size.isValid() ? size.height() : std::max(plot_->height(), 420);
  // The exported picture carries its title.
  auto* titleElement = new QCPTextElement(plot_, title_, QFont(font().family(), 10, QFont::Bold));
  plot_->plotLayout()->insertRow(0);
  plot_->plotLayout()->addElement(0, 0, titleElement);
  hideCursor();
  // Each format is rendered into memory and written by the core's atomic writer (a symlink
  // kept, the mode kept, a read-only or non-regular target refused), never by Qt's own files.
  bool ok = false;
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (suffix == "png") {
    ok = plot_->toPixmap(w, h, 2.0).save(&buffer, "PNG");
  } else if (suffix == "pdf") {
    // As QCustomPlot::savePdf, onto a device: one page of w x h points, vector pens.
    QPdfWriter pdf(&buffer);
    pdf.setCreator(QStringLiteral("FIVEBAR Anti-Windup Studio"));
    pdf.setTitle(title_);
    QPageLayout layout;
    layout.setMode(QPageLayout::FullPageMode);
    layout.setOrientation(QPageLayout::Portrait);
    layout.setMargins(QMarginsF(0, 0, 0, 0));
    layout.setPageSize(QPageSize(QSize(w, h), QPageSize::Point, QString(), QPageSize::ExactMatch));
    pdf.setPageLayout(layout);
    QCPPainter painter;
    if (painter.begin(&pdf)) {
      painter.setMode(QCPPainter::pmVectorized);
      painter.setMode(QCPPainter::pmNoCaching);
      painter.setMode(QCPPainter::pmNonCosmetic);
      painter.setWindow(QRect(0, 0, w, h));
      plot_->toPainter(&painter, w, h);
      ok = painter.end();
    }
  } else if (suffix == "svg") {
    QSvgGenerator gen;
    gen.setOutputDevice(&buffer);
    gen.setSize(QSize(w, h));
    gen.setViewBox(QRect(0, 0, w, h));
    gen.setTitle(title_);
    gen.setDescription(QStringLiteral("FIVEBAR Anti-Windup Studio"));
    QCPPainter painter;
    if (painter.begin(&gen)) {
      plot_->toPainter(&painter, w, h);
      ok = painter.end();
    }
  } else {
    if (error) *error = tr("Unknown image format \"%1\" (png, pdf or svg)").arg(suffix);
  }
  plot_->plotLayout()->remove(titleElement);
  plot_->plotLayout()->simplify();
  redraw();
  buffer.close();
  if (ok && bytes.isEmpty()) ok = false;
  if (!ok && error && error->isEmpty()) *error = tr("Could not render %1").arg(path);
  return ok && saveAtomically(path, bytes, error);
}

}  // namespace fivebar::ui
