#include "ui/plots/workspace_plot.h"

#include <qcustomplot.h>
#include <QComboBox>
#include <QHBoxLayout>
#include <algorithm>

#include "core/model/fivebar.hpp"
#include "ui/model/divergence.h"
#include "ui/model/mode_style.h"

namespace fivebar::ui {
namespace {

constexpr double kDecimate = 2e-4;  // m: a path point is kept once it moved this far
// The moving parts (paths, mechanism, markers) on a buffered layer of their own, above the
// static ones (workspace, boundary, reference, axes, legend).
constexpr const char* kLiveLayer = "live";

// The shaded workspace: its picture drawn straight into the visible part of its rectangle,
// filtered as it is drawn. QCPItemPixmap would first scale the whole picture to the whole
// rectangle (in the zoomed views many times the plot's size), again whenever the view's scale
// changes, i.e. at nearly every parameter change (the paths move the fit): 7 ms of a 1178 px
// wide plot's 10 ms replot.
class ShadeItem : public QCPItemPixmap {
 public:
  using QCPItemPixmap::QCPItemPixmap;

 protected:
  void draw(QCPPainter* painter) override {
    if (mPixmap.isNull()) return;
    const QRectF target =
        QRectF(topLeft->pixelPosition(), bottomRight->pixelPosition()).normalized();
    const QRectF visible = target.intersected(QRectF(clipRect()));
    if (visible.isEmpty() || target.width() <= 0 || target.height() <= 0) return;
    const double sx = mPixmap.width() / target.width(), sy = mPixmap.height() / target.height();
    const QRectF source((visible.left() - target.left()) * sx, (visible.top() - target.top()) * sy,
                        visible.width() * sx, visible.height() * sy);
    painter->setRenderHint(QPainter::SmoothPixmapTransform, true);
    painter->drawPixmap(visible, mPixmap, source);
  }
};

// The mechanism's rods: on the screen, each rod a line of its own with flat ends, which
// QPainter's raster engine draws with its line rasterizer; a thick polyline with round joins
// goes through its general path stroker (~10 times slower). Every rod ends under a marker
// (motor, elbow, end effector), which hides the joins. Exports (vector or scaled) draw the
// polyline with its round joins.
class RodsCurve final : public QCPCurve {
 public:
  using QCPCurve::QCPCurve;

 protected:
  void drawCurveLine(QCPPainter* painter, const QVector<QPointF>& lines) const override {
    if (painter->modes().testFlag(QCPPainter::pmVectorized) ||
        painter->modes().testFlag(QCPPainter::pmNoCaching) ||
        painter->pen().style() != Qt::SolidLine) {
      QCPCurve::drawCurveLine(painter, lines);
      return;
    }
    QVector<QLineF> rods;
    for (int i = 1; i < lines.size(); ++i)
      if (std::isfinite(lines[i - 1].x()) && std::isfinite(lines[i - 1].y()) &&
          std::isfinite(lines[i].x()) && std::isfinite(lines[i].y()))
        rods.append(QLineF(lines[i - 1], lines[i]));
    QPen pen = painter->pen();
    pen.setCapStyle(Qt::FlatCap);
    painter->setPen(pen);
    painter->drawLines(rods);
  }
};

QCPCurve* makeCurve(QCustomPlot* p, const QPen& pen, const QString& name, bool legend,
                    bool rods = false) {
  auto* c = rods ? new RodsCurve(p->xAxis, p->yAxis) : new QCPCurve(p->xAxis, p->yAxis);
  c->setPen(pen);
  c->setName(name);
  if (!legend) c->removeFromLegend();
  return c;
}

}  // namespace

WorkspacePlot::WorkspacePlot(QWidget* parent)
    : PlotPanel("workspace", tr("Workspace and paths (Fig. 8, 9)"), parent) {
  QCustomPlot* p = plot();
  p->xAxis->setLabel(tr("x [m]"));
  p->yAxis->setLabel(tr("y [m]"));
  setEqualAxes(p->axisRect());
  setLegendOnTop();
  p->addLayer(kLiveLayer, p->layer("legend"), QCustomPlot::limAbove);
  p->layer(kLiveLayer)->setMode(QCPLayer::lmBuffered);
  connect(p, &QCustomPlot::afterReplot, this, [this, p] {
    drawnRange_ = QRectF(QPointF(p->xAxis->range().lower, p->yAxis->range().lower),
                         QPointF(p->xAxis->range().upper, p->yAxis->range().upper));
    drawnSize_ = p->size();
  });
  view_ = new QComboBox(this);
  view_->addItem(tr("Mechanism and path"), static_cast<int>(View::Mechanism));
  view_->addItem(tr("Path detail (Fig. 9)"), static_cast<int>(View::Path));
  view_->addItem(tr("Whole workspace (Fig. 8)"), static_cast<int>(View::Workspace));
  view_->setToolTip(tr("What the view shows; wheel: zoom, drag: pan, double-click: fit"));
  header()->insertWidget(0, view_);
  connect(view_, &QComboBox::currentIndexChanged, this, [this] {
    fitAll();
    redraw();
  });
}

void WorkspacePlot::setView(View v) {
  view_->setCurrentIndex(view_->findData(static_cast<int>(v)));
}

int WorkspacePlot::mechanismLane() const {
  if (scene_.focusLane >= 0) return scene_.focusLane;
  for (size_t i = 0; i < scene_.lanes.size(); ++i)
    if (scene_.lanes[i].trace && !scene_.lanes[i].trace->rows.empty()) return static_cast<int>(i);
  return -1;
}

void WorkspacePlot::setScene(const PlotScene& scene) {
  PlotPanel::setScene(scene);
  QCustomPlot* p = plot();
  p->clearPlottables();
  paths_.assign(scene.lanes.size(), nullptr);
  lastKept_.assign(scene.lanes.size(), Vec2(1e9, 1e9));
  liveTime_ = hoverTime_ = mechTime_ = nan();

  // The workspace: where poseOk holds (shaded) and its boundary.
  if (shade_) shade_->setVisible(false);
  if (scene.boundary && scene.boundary->nx > 0) {
    const WorkspaceBoundary& w = *scene.boundary;
    if (regionOf_ != &w || region_.isNull()) {
      // One pixel per grid cell (rows from the top), smoothed up four times.
      // Opaque (outside = the plot's white): a plain copy per frame, no blending.
      QImage cells(w.nx, w.ny, QImage::Format_RGB32);
      const QRgb inside = qRgb(0xea, 0xf2, 0xfb), outside = qRgb(0xff, 0xff, 0xff);
      for (int j = 0; j < w.ny; ++j)
        for (int i = 0; i < w.nx; ++i)
          cells.setPixel(i, w.ny - 1 - j, w.inside(i, j) ? inside : outside);
      region_ = QPixmap::fromImage(
          cells.scaled(4 * w.nx, 4 * w.ny, Qt::IgnoreAspectRatio, Qt::SmoothTransformation));
      regionOf_ = &w;
    }
    // One item for all scenes: it keeps its scaled picture while the view's scale stays
    // (a new item would rescale the whole picture smoothly at every parameter change).
    if (!shade_) {
      shade_ = new ShadeItem(p);
      shade_->setLayer("background");  // beneath the grid and every curve
      keepItem(shade_);
    }
    if (shadeOf_ != &w) {
      shade_->setPixmap(region_);
      shade_->topLeft->setCoords(w.x0 - 0.5 * w.dx, w.y0 + (w.ny - 0.5) * w.dy);
      shade_->bottomRight->setCoords(w.x0 + (w.nx - 0.5) * w.dx, w.y0 - 0.5 * w.dy);
      shadeOf_ = &w;
    }
    shade_->setVisible(true);
    bool first = true;
    for (const auto& full : w.polylines) {
      auto* c = makeCurve(p, QPen(QColor(0x6a, 0x8c, 0xb0), 1.0), tr("workspace boundary"), first);
      first = false;
      const std::vector<Vec2> line = simplified(full, 1e-4);
      QVector<double> t, x, y;
      for (size_t k = 0; k < line.size(); ++k) {
        t << static_cast<double>(k);
        x << line[k].x();
        y << line[k].y();
      }
      c->setData(t, x, y, true);
    }
  }
  // The reference path.
  if (scene.trajectory) {
    auto* ref = makeCurve(p, QPen(referenceColor(), 1.0, Qt::DashLine), tr("reference"), true);
    const Trajectory& traj = *scene.trajectory;
    const int n = 1500;
    std::vector<Vec2> pts;
    for (int i = 0; i <= n; ++i) pts.push_back(traj.eval(traj.duration() * i / n).x);
    pts = simplified(pts, 2e-5);
    QVector<double> t, x, y;
    for (size_t i = 0; i < pts.size(); ++i) {
      t << static_cast<double>(i);
      x << pts[i].x();
      y << pts[i].y();
    }
    ref->setData(t, x, y, true);
  }
  // The mechanism beneath the paths (its rods would hide them). Opaque: the grey that the
  // translucent rods drawn before (0x404040 at alpha 150) had over the workspace's shade.
  // QPainter's raster engine blends a translucent antialiased thick line ~25 times slower
  // than it draws an opaque one (0.55 of the workspace's 1.6 ms replot).
  const int ml = mechanismLane();
  links_ =
      makeCurve(p, QPen(QColor(0x86, 0x89, 0x8d), 3.0, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin),
                ml >= 0 ? tr("mechanism (%1)").arg(scene.lanes[static_cast<size_t>(ml)].label)
                        : tr("mechanism"),
                true, true);
  links_->setLayer(kLiveLayer);
  joints_ = makeCurve(p, QPen(Qt::NoPen), {}, false);
  joints_->setLayer(kLiveLayer);
  joints_->setLineStyle(QCPCurve::lsNone);
  joints_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle,
                                           QPen(QColor(0x40, 0x40, 0x40), 1.5), Qt::white, 7));
  motors_ = makeCurve(p, QPen(Qt::NoPen), {}, false);
  motors_->setLineStyle(QCPCurve::lsNone);
  motors_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssSquare,
                                           QPen(QColor(0x20, 0x20, 0x20), 1.5),
                                           QColor(0xff, 0xc0, 0x00), 13));
  // One path per lane.
  for (size_t l = 0; l < scene.lanes.size(); ++l) {
    const PlotLane& lane = scene.lanes[l];
    if (!lane.trace) continue;
    QPen pen = lanePen(static_cast<int>(l), 1.0);
    paths_[l] = makeCurve(p, pen, lane.label, true);
    paths_[l]->setLayer(kLiveLayer);
  }
  effector_ = makeCurve(p, QPen(Qt::NoPen), {}, false);
  effector_->setLayer(kLiveLayer);
  effector_->setLineStyle(QCPCurve::lsNone);
  const QColor ec = ml >= 0 ? scene.lanes[static_cast<size_t>(ml)].color : referenceColor();
  effector_->setScatterStyle(
      QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(Qt::white, 1.5), ec, 11));
  markers_ = makeCurve(p, QPen(Qt::NoPen), {}, false);
  markers_->setLayer(kLiveLayer);
  markers_->setLineStyle(QCPCurve::lsNone);
  markers_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle,
                                            QPen(QColor(0x20, 0x20, 0x20), 1.2), Qt::white, 6));
  diverged_ = makeCurve(p, QPen(Qt::NoPen), tr("diverged"), false);
  diverged_->setLayer(kLiveLayer);
  diverged_->setLineStyle(QCPCurve::lsNone);
  diverged_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCross,
                                             QPen(QColor(0xd6, 0x27, 0x28), 2.5), Qt::NoBrush, 14));

  // The motors stand still.
  const RobotParams& rp = scene.params.robot;
  motors_->setData({0.0, 1.0}, {rp.A[0].x(), rp.A[1].x()}, {rp.A[0].y(), rp.A[1].y()}, true);
  drawMechanism(nan());
}

void WorkspacePlot::appendRows(int lane, size_t from, size_t to) {
  if (lane < 0 || lane >= static_cast<int>(paths_.size()) || !paths_[static_cast<size_t>(lane)])
    return;
  const Trace* tr = scene_.lanes[static_cast<size_t>(lane)].trace;
  to = std::min(to, tr->rows.size());
  QVector<double> t, x, y;
  if (from == 0 && tr->rows.size() == to && !scene_.live) {
    // A whole run: the path simplified to 10 um (the distortion is of the order of 1 mm).
    std::vector<Vec2> pts;
    pts.reserve(to);
    for (size_t i = 0; i < to; ++i) {
      const Vec2 pnt(tr->rows[i][kX], tr->rows[i][kY]);
      if (!std::isfinite(pnt.x()) || !std::isfinite(pnt.y())) continue;
      pts.push_back(pnt);
    }
    pts = simplified(pts, 1e-5);
    t.reserve(static_cast<int>(pts.size()));
    x.reserve(static_cast<int>(pts.size()));
    y.reserve(static_cast<int>(pts.size()));
    for (size_t i = 0; i < pts.size(); ++i) {
      t << static_cast<double>(i);
      x << pts[i].x();
      y << pts[i].y();
    }
    paths_[static_cast<size_t>(lane)]->setData(t, x, y, true);
    return;
  }
  Vec2& last = lastKept_[static_cast<size_t>(lane)];
  for (size_t i = from; i < to; ++i) {
    const Trace::Row& r = tr->rows[i];
    const Vec2 pnt(r[kX], r[kY]);
    if (!std::isfinite(pnt.x()) || !std::isfinite(pnt.y())) continue;
    if ((pnt - last).norm() < kDecimate && i + 1 != to) continue;
    last = pnt;
    t << r[kT];
    x << pnt.x();
    y << pnt.y();
  }
  paths_[static_cast<size_t>(lane)]->addData(t, x, y, true);
}

void WorkspacePlot::laneFinished(int lane) {
  // Mark where diverged lanes stopped.
  QVector<double> t, x, y;
  for (size_t l = 0; l < scene_.lanes.size(); ++l) {
    const PlotLane& pl = scene_.lanes[l];
    if (!pl.finished || !pl.metrics.diverged || !pl.trace || pl.trace->rows.empty()) continue;
    const Trace::Row& r = pl.trace->rows.back();
    t << static_cast<double>(l);
    x << r[kX];
    y << r[kY];
    if (paths_[l]) paths_[l]->setName(tr("%1 (%2)").arg(pl.label, divergenceLabel(pl.metrics)));
  }
  (void)lane;
  if (diverged_) diverged_->setData(t, x, y, true);
}

double WorkspacePlot::defaultTime() const {
  if (std::isfinite(liveTime_)) return liveTime_;
  const int ml = mechanismLane();
  if (ml < 0) return nan();
  const Trace* tr = scene_.lanes[static_cast<size_t>(ml)].trace;
  if (!tr || tr->rows.empty()) return nan();
  // Mid-motion of the last part (the overloaded one): where the reference is fastest.
  const int lastPart = scene_.trajectory ? scene_.trajectory->parts() - 1 : 0;
  size_t best = tr->rows.size() - 1;
  double vmax = -1;
  for (size_t i = 0; i < tr->rows.size(); ++i) {
    const Trace::Row& r = tr->rows[i];
    const double v = r[kVxRef] * r[kVxRef] + r[kVyRef] * r[kVyRef];  // |xdot_ref|^2
    if (static_cast<int>(r[kPart]) == lastPart && v > vmax) {
      vmax = v;
      best = i;
    }
  }
  return tr->rows[best][kT];
}

void WorkspacePlot::drawMechanism(double t) {
  if (!links_) return;
  const double tm = std::isfinite(t) ? t : defaultTime();
  mechTime_ = tm;
  const int ml = mechanismLane();
  const long row = std::isfinite(tm) ? rowAt(ml, tm) : -1;
  if (row < 0) {
    links_->data()->clear();
    joints_->data()->clear();
    effector_->data()->clear();
    markers_->data()->clear();
    return;
  }
  const Trace::Row& r = scene_.lanes[static_cast<size_t>(ml)].trace->rows[static_cast<size_t>(row)];
  const FiveBar fb(scene_.params.robot);
  const Vec2 q(r[kQ1], r[kQ2]);
  const auto B = fb.elbows(q);
  Vec2 E;
  if (!fb.tryForward(q, E)) E = Vec2(r[kX], r[kY]);
  const auto& A = scene_.params.robot.A;
  links_->setData({0, 1, 2, 3, 4}, {A[0].x(), B[0].x(), E.x(), B[1].x(), A[1].x()},
                  {A[0].y(), B[0].y(), E.y(), B[1].y(), A[1].y()}, true);
  joints_->setData({0, 1}, {B[0].x(), B[1].x()}, {B[0].y(), B[1].y()}, true);
  effector_->setData({0}, {E.x()}, {E.y()}, true);
  // Every lane's position at the same time.
  QVector<double> mt, mx, my;
  if (std::isfinite(hoverTime_)) {
    for (size_t l = 0; l < scene_.lanes.size(); ++l) {
      const long i = rowAt(static_cast<int>(l), tm);
      if (i < 0) continue;
      const Trace::Row& rr = scene_.lanes[l].trace->rows[static_cast<size_t>(i)];
      mt << static_cast<double>(l);
      mx << rr[kX];
      my << rr[kY];
    }
  }
  markers_->setData(mt, mx, my, true);
}

void WorkspacePlot::followTime(double t) {
  liveTime_ = t;
  if (!std::isfinite(hoverTime_)) drawMechanism(t);
}

void WorkspacePlot::setCursorTime(double t) {
  hoverTime_ = t;
  drawMechanism(t);
  redraw();
}

void WorkspacePlot::redrawFrame() {
  QCustomPlot* p = plot();
  const QRectF range(QPointF(p->xAxis->range().lower, p->yAxis->range().lower),
                     QPointF(p->xAxis->range().upper, p->yAxis->range().upper));
  const bool sameView =
      isVisible() && range == drawnRange_ && p->size() == drawnSize_ && p->legend->itemCount() > 0;
  if (sameView && (!autoFitting() || fitBox() == lastFit_))
    p->layer(kLiveLayer)->replot();
  else
    redraw();
}

void WorkspacePlot::fitAll() {
  const Box b = fitBox();
  lastFit_ = b;
  fitEqual(plot()->axisRect(), b.x0, b.x1, b.y0, b.y1);
}

WorkspacePlot::Box WorkspacePlot::fitBox() const {
  const auto mode = static_cast<View>(view_->currentData().toInt());
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  const auto include = [&](const Vec2& v) {
    x0 = std::min(x0, v.x());
    x1 = std::max(x1, v.x());
    y0 = std::min(y0, v.y());
    y1 = std::max(y1, v.y());
  };
  if (scene_.trajectory) {
    const Trajectory& traj = *scene_.trajectory;
    for (int i = 0; i <= 400; ++i) include(traj.eval(traj.duration() * i / 400).x);
  }
  const std::vector<bool> fit = lanesToFit();
  for (size_t l = 0; l < scene_.lanes.size(); ++l) {
    const Trace* tr = scene_.lanes[l].trace;
    if (!tr || !fit[l]) continue;
    for (size_t i = 0; i < tr->rows.size(); i += 16)
      include(Vec2(tr->rows[i][kX], tr->rows[i][kY]));
  }
  const RobotParams& rp = scene_.params.robot;
  if (mode == View::Mechanism || mode == View::Workspace) {
    include(rp.A[0]);
    include(rp.A[1]);
    // The elbows along the reference.
    if (scene_.trajectory) {
      const FiveBar fb(rp);
      const Trajectory& traj = *scene_.trajectory;
      for (int i = 0; i <= 40; ++i) {
        Vec2 q;
        if (fb.tryInverse(traj.eval(traj.duration() * i / 40).x, q))
          for (const Vec2& b : fb.elbows(q)) include(b);
      }
    }
  }
  if (mode == View::Workspace && scene_.boundary && scene_.boundary->nx > 0) {
    include(scene_.boundary->lo);
    include(scene_.boundary->hi);
  }
  if (x0 > x1) {
    x0 = -0.5;
    x1 = 0.5;
    y0 = -0.1;
    y1 = 0.7;
  }
  const double m = (mode == View::Path ? 0.08 : 0.05) * std::max(x1 - x0, y1 - y0) + 1e-3;
  return {x0 - m, x1 + m, y0 - m, y1 + m};
}

}  // namespace fivebar::ui
