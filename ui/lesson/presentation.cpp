#include "ui/lesson/presentation.h"

#include <qcustomplot.h>
#include <QDockWidget>
#include <QLabel>
#include <QMenuBar>
#include <QSplitter>
#include <QStatusBar>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "ui/main_window.h"
#include "ui/plots/plot_panel.h"
#include "ui/plots/workspace_plot.h"

namespace fivebar::ui {
namespace {

// Each scaled attribute keeps what the plot itself drew in a dynamic property of its object,
// so that a factor is always applied to the plot's own value (a plot rebuilds its curves and
// items at every run: new ones have no property yet and are scaled from what they are).
template <typename T>
T baseValue(QObject* o, const char* key, const T& current, bool restore) {
  const QVariant v = o->property(key);
  const T base = v.isValid() ? v.value<T>() : current;
  o->setProperty(key, restore ? QVariant() : QVariant::fromValue(base));
  return base;
}

QFont scaledFont(QObject* o, const char* key, const QFont& current, double f) {
  QFont font = baseValue<QFont>(o, key, current, f == 1.0);
  if (f == 1.0) return font;
  if (font.pointSizeF() > 0)
    font.setPointSizeF(font.pointSizeF() * f);
  else if (font.pixelSize() > 0)
    font.setPixelSize(static_cast<int>(std::lround(font.pixelSize() * f)));
  return font;
}

QPen scaledPen(QObject* o, const char* key, const QPen& current, double f) {
  QPen pen = baseValue<QPen>(o, key, current, f == 1.0);
  if (f == 1.0) return pen;
  pen.setWidthF(std::max(1.0, pen.widthF()) * f);  // a cosmetic pen (0) is 1 px wide
  return pen;
}

double scaledNumber(QObject* o, const char* key, double current, double f) {
  const double base = baseValue<double>(o, key, current, f == 1.0);
  return base * f;
}

// A text scaled wider than `avail` pixels is made smaller until it fits, never smaller than the
// plot drew it (scaled by f): a plot wraps its texts at its own font, not at the scaled one.
int widestLine(const QFont& font, const QString& text) {
  int widest = 0;
  const QFontMetrics fm(font);
  for (const QString& line : text.split('\n'))
    widest = std::max(widest, fm.horizontalAdvance(line));
  return widest;
}

QFont fitted(QFont font, const QString& text, int avail, double f) {
  if (font.pointSizeF() <= 0 || f <= 1.0) return font;
  const int widest = widestLine(font, text);
  if (widest > avail && avail > 0)
    font.setPointSizeF(std::max(font.pointSizeF() / f, font.pointSizeF() * avail / widest));
  return font;
}

void scaleAxis(QCPAxis* a, double f) {
  a->setTickLabelFont(scaledFont(a, "pres_tick_font", a->tickLabelFont(), f));
  a->setLabelFont(scaledFont(a, "pres_label_font", a->labelFont(), f));
  a->setBasePen(scaledPen(a, "pres_base_pen", a->basePen(), f));
  a->setTickPen(scaledPen(a, "pres_tick_pen", a->tickPen(), f));
}

void scaleItem(QCPAbstractItem* item, double f) {
  if (auto* t = qobject_cast<QCPItemText*>(item)) {
    t->setFont(scaledFont(t, "pres_font", t->font(), f));
  } else if (auto* l = qobject_cast<QCPItemLine*>(item)) {
    l->setPen(scaledPen(l, "pres_pen", l->pen(), f));
    QCPLineEnding head = l->head();
    if (head.style() != QCPLineEnding::esNone) {
      head.setWidth(scaledNumber(l, "pres_head_w", head.width(), f));
      head.setLength(scaledNumber(l, "pres_head_l", head.length(), f));
      l->setHead(head);
    }
  } else if (auto* s = qobject_cast<QCPItemStraightLine*>(item)) {
    s->setPen(scaledPen(s, "pres_pen", s->pen(), f));
  } else if (auto* c = qobject_cast<QCPItemCurve*>(item)) {
    c->setPen(scaledPen(c, "pres_pen", c->pen(), f));
  } else if (auto* r = qobject_cast<QCPItemRect*>(item)) {
    r->setPen(scaledPen(r, "pres_pen", r->pen(), f));
  } else if (auto* e = qobject_cast<QCPItemEllipse*>(item)) {
    e->setPen(scaledPen(e, "pres_pen", e->pen(), f));
  } else if (auto* tr = qobject_cast<QCPItemTracer*>(item)) {
    tr->setPen(scaledPen(tr, "pres_pen", tr->pen(), f));
    tr->setSize(scaledNumber(tr, "pres_size", tr->size(), f));
  }
}

void scalePlottable(QCPAbstractPlottable* pl, double f) {
  pl->setPen(scaledPen(pl, "pres_pen", pl->pen(), f));
  if (auto* g = qobject_cast<QCPGraph*>(pl)) {
    QCPScatterStyle st = g->scatterStyle();
    if (!st.isNone()) {
      st.setSize(scaledNumber(g, "pres_marker", st.size(), f));
      g->setScatterStyle(st);
    }
  } else if (auto* c = qobject_cast<QCPCurve*>(pl)) {
    QCPScatterStyle st = c->scatterStyle();
    if (!st.isNone()) {
      st.setSize(scaledNumber(c, "pres_marker", st.size(), f));
      c->setScatterStyle(st);
    }
  }
}

}  // namespace

void PresentationMode::scalePlot(PlotPanel* panel, double f) {
  QCustomPlot* p = panel->plot();
  // The plot's own widgets (header, captions) follow the panel's font.
  panel->setFont(scaledFont(panel, "pres_widget_font", panel->font(), f));
  for (QCPAxisRect* r : p->axisRects())
    for (QCPAxis* a : r->axes()) scaleAxis(a, f);
  for (QCPLayoutElement* e : p->plotLayout()->elements(true)) {
    if (auto* cs = qobject_cast<QCPColorScale*>(e)) scaleAxis(cs->axis(), f);
    if (auto* te = qobject_cast<QCPTextElement*>(e))
      te->setFont(fitted(scaledFont(te, "pres_font", te->font(), f), te->text(),
                         p->width() - te->margins().left() - te->margins().right() - 8, f));
  }
  for (QCPLegend* lg : p->findChildren<QCPLegend*>()) {
    lg->setFont(scaledFont(lg, "pres_font", lg->font(), f));
    const QSize icon = baseValue<QSize>(lg, "pres_icon", lg->iconSize(), f == 1.0);
    lg->setIconSize(static_cast<int>(icon.width() * f), static_cast<int>(icon.height() * f));
    std::vector<int> widths;
    const int full = p->width() - lg->margins().left() - lg->margins().right() - 8;
    for (int i = 0; i < lg->itemCount(); ++i)
      if (QCPAbstractLegendItem* it = lg->item(i)) {
        it->setFont(scaledFont(it, "pres_font", it->font(), f));
        auto* pi = qobject_cast<QCPPlottableLegendItem*>(it);
        if (pi && it->minimumOuterSizeHint().width() > full) {  // wider than the plot: smaller
          const int textRoom = full - (it->minimumOuterSizeHint().width() -
                                       widestLine(it->font(), pi->plottable()->name()));
          it->setFont(fitted(it->font(), pi->plottable()->name(), textRoom, f));
        }
        widths.push_back(it->minimumOuterSizeHint().width());
      }
    // A legend in a row above the plot (PlotPanel::setLegendOnTop) wraps by its entries'
    // widths, measured before they were scaled: wrapped again at their scaled widths.
    if (lg->layout() == p->axisRect()->insetLayout() || widths.empty()) continue;
    const int avail = p->width() - lg->margins().left() - lg->margins().right() - 8;
    int wrap = 1;
    for (int k = static_cast<int>(widths.size()); k > 1 && wrap == 1; --k) {
      std::vector<int> col(static_cast<size_t>(k), 0);
      for (size_t i = 0; i < widths.size(); ++i)
        col[i % static_cast<size_t>(k)] = std::max(col[i % static_cast<size_t>(k)], widths[i]);
      int total = (k - 1) * lg->columnSpacing();
      for (int c : col) total += c;
      if (total <= avail) wrap = k;
    }
    if (wrap != lg->wrap()) {
      lg->setWrap(wrap);
      lg->setFillOrder(QCPLegend::foColumnsFirst, true);
    }
  }
  for (int i = 0; i < p->plottableCount(); ++i) scalePlottable(p->plottable(i), f);
  for (int i = 0; i < p->itemCount(); ++i) scaleItem(p->item(i), f);
}

PresentationMode::PresentationMode(MainWindow* window) : QObject(window), w_(window) {
  for (PlotPanel* p : w_->plots()) p->plot()->installEventFilter(this);
}

PresentationMode::~PresentationMode() = default;

bool PresentationMode::eventFilter(QObject* watched, QEvent* event) {
  if (event->type() == QEvent::MouseButtonPress)
    for (PlotPanel* p : w_->plots())
      if (p->plot() == watched) lastClicked_ = p->id();
  return QObject::eventFilter(watched, event);
}

void PresentationMode::setScale(double s) {
  scale_ = std::clamp(s, 1.0, 3.0);
  if (!active_) return;
  for (PlotPanel* p : onStage_) p->redraw();  // scaled before the replot
  if (captionLabel_) {
    QFont f = w_->font();
    f.setPointSizeF(f.pointSizeF() * 1.2 * scale_);
    f.setBold(true);
    captionLabel_->setFont(f);
  }
}

void PresentationMode::setPlots(const QStringList& ids) {
  plots_ = ids;
  if (active_) arrange();
}

void PresentationMode::setCaption(const QString& text) {
  caption_ = text;
  if (captionLabel_) {
    captionLabel_->setText(text);
    captionLabel_->setVisible(!text.isEmpty());
  }
}

QStringList PresentationMode::shownPlots() const {
  QStringList out;
  for (const QString& id : plots_)
    if (w_->plot(id) && !out.contains(id) && out.size() < 2) out << id;
  if (!out.isEmpty()) return out;
  const QString first = lastClicked_.isEmpty() ? QStringLiteral("workspace") : lastClicked_;
  out << first;
  out << (first == QLatin1String("actuation") ? QStringLiteral("workspace")
                                              : QStringLiteral("actuation"));
  return out;
}

void PresentationMode::enter() {
  if (active_) return;
  active_ = true;
  savedState_ = w_->saveState();
  hiddenBars_.clear();
  for (QWidget* bar : w_->findChildren<QWidget*>(QString(), Qt::FindDirectChildrenOnly)) {
    if (!bar->isVisible()) continue;
    if (qobject_cast<QToolBar*>(bar) || qobject_cast<QDockWidget*>(bar) ||
        qobject_cast<QStatusBar*>(bar) || qobject_cast<QMenuBar*>(bar)) {
      hiddenBars_.emplace_back(bar);
      bar->hide();
    }
  }
  // The stage: a caption and the plots, as the central widget while presenting.
  QWidget* central = w_->takeCentralWidget();  // the workspace plot
  if (central) {
    central->setParent(w_);
    central->hide();
  }
  stage_ = new QWidget;
  stage_->setObjectName("presentation_stage");
  stage_->setAutoFillBackground(true);
  auto* box = new QVBoxLayout(stage_);
  box->setContentsMargins(8, 6, 8, 6);
  box->setSpacing(6);
  captionLabel_ = new QLabel(caption_);
  captionLabel_->setObjectName("presentation_caption");
  captionLabel_->setWordWrap(true);
  // Rich text always: the lesson session escapes the file's strings in it (an <img> in a
  // title must not load a file), and adds the verdict's markup.
  captionLabel_->setTextFormat(Qt::RichText);
  captionLabel_->setVisible(!caption_.isEmpty());
  box->addWidget(captionLabel_);
  splitter_ = new QSplitter;
  splitter_->setChildrenCollapsible(false);
  box->addWidget(splitter_, 1);
  w_->setCentralWidget(stage_);
  stage_->show();  // a layout shows a new child only later (queued)
  arrange();
  setScale(scale_);
  emit activeChanged(true);
}

void PresentationMode::arrange() {
  putBack();
  const QStringList ids = shownPlots();
  for (const QString& id : ids) {
    PlotPanel* p = w_->plot(id);
    splitter_->addWidget(p);  // out of its dock (or the hidden central slot)
    p->show();
    onStage_.push_back(p);
    connect(p->plot(), &QCustomPlot::beforeReplot, this, [this, p] { scalePlot(p, scale_); });
  }
  splitter_->setOrientation(w_->width() >= 1.2 * w_->height() ? Qt::Horizontal : Qt::Vertical);
  if (onStage_.size() == 2) {
    const int total = splitter_->orientation() == Qt::Horizontal ? w_->width() : w_->height();
    splitter_->setSizes({total * 3 / 5, total * 2 / 5});
  }
  refit(onStage_);
}

void PresentationMode::refit(const std::vector<PlotPanel*>& plots) {
  for (PlotPanel* p : plots) {
    if (!keeper_ || !keeper_(p)) p->fitAll();
    p->redraw();
  }
  // A lesson view of an equally scaled plot depends on the plot's size: given again once the
  // new layout has settled.
  if (!keeper_) return;
  std::vector<QPointer<PlotPanel>> later(plots.begin(), plots.end());
  QTimer::singleShot(0, this, [this, later] {
    for (const auto& p : later)
      if (p && keeper_ && keeper_(p)) p->redraw();
  });
}

void PresentationMode::putBack() {
  for (PlotPanel* p : onStage_) {
    disconnect(p->plot(), &QCustomPlot::beforeReplot, this, nullptr);
    scalePlot(p, 1.0);
    if (p == w_->workspacePlot()) {
      p->setParent(w_);
      p->hide();
    } else if (QDockWidget* d = w_->plotDock(p->id())) {
      d->setWidget(p);
    }
  }
  onStage_.clear();
}

void PresentationMode::leave() {
  if (!active_) return;
  active_ = false;
  putBack();
  QWidget* stage = w_->takeCentralWidget();
  w_->setCentralWidget(w_->workspacePlot());
  w_->workspacePlot()->show();
  delete stage;
  stage_ = nullptr;
  captionLabel_ = nullptr;
  splitter_ = nullptr;
  for (const auto& bar : hiddenBars_)
    if (bar) bar->show();
  hiddenBars_.clear();
  w_->restoreState(savedState_);
  refit(w_->plots());
  emit activeChanged(false);
}

}  // namespace fivebar::ui
