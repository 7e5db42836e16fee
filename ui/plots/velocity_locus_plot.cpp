#include "ui/plots/velocity_locus_plot.h"

#include <qcustomplot.h>
#include <QComboBox>
#include <QHBoxLayout>
#include <algorithm>

#include "ui/model/mode_style.h"

namespace fivebar::ui {
namespace {

constexpr double kDecimate = 1e-4;  // m/s

Vec2 velocityError(const Trace::Row& r) {
  return Vec2(r[kVxRef] - r[kVx], r[kVyRef] - r[kVy]);
}

}  // namespace

VelocityLocusPlot::VelocityLocusPlot(QWidget* parent)
    : PlotPanel("velocity_locus", tr("Velocity-error locus (Fig. 13)"), parent) {
  QCustomPlot* p = plot();
  p->xAxis->setLabel(tr("ẋ_ref − ẋ [m/s]"));
  p->yAxis->setLabel(tr("ẏ_ref − ẏ [m/s]"));
  setEqualAxes(p->axisRect());
  setLegendOnTop();
  part_ = new QComboBox(this);
  part_->setToolTip(tr("The part of the trajectory whose velocity errors are drawn"));
  header()->insertWidget(0, part_);
  connect(part_, &QComboBox::activated, this, [this] {
    rebuild(true);
    fitAll();
    redraw();
  });
}

int VelocityLocusPlot::part() const {
  return part_->count() ? part_->currentData().toInt() : -1;
}

bool VelocityLocusPlot::inPart(const Trace::Row& r) const {
  const int p = part();
  return p < 0 || static_cast<int>(r[kPart]) == p;
}

void VelocityLocusPlot::setScene(const PlotScene& scene) {
  const int previous = part_->count() ? part_->currentData().toInt() : -2;
  part_->blockSignals(true);
  const int parts = scene.trajectory ? scene.trajectory->parts() : 0;
  // The choices again only when the number of parts changed (a new combo box content
  // repaints the plot's whole header at every parameter change).
  if (part_->count() != parts + 1) {
    part_->clear();
    for (int i = 0; i < parts; ++i) part_->addItem(tr("Part %1").arg(i + 1), i);
    part_->addItem(tr("Whole run"), -1);
  }
  // The paper shows the second part (the overloaded diagonal); keep the user's choice.
  int idx = part_->findData(previous);
  if (idx < 0 || previous == -2) idx = std::max(0, parts - 1);
  part_->setCurrentIndex(idx);
  part_->blockSignals(false);
  PlotPanel::setScene(scene);
  rebuild(false);
}

void VelocityLocusPlot::rebuild(bool withData) {
  QCustomPlot* p = plot();
  p->clearPlottables();
  p->clearItems();
  PlotPanel::setScene(scene_);  // drops the cursor items with the curves
  loci_.assign(scene_.lanes.size(), nullptr);
  lastKept_.assign(scene_.lanes.size(), Vec2(1e9, 1e9));
  // The reference direction of the part (its chord), through the origin.
  dir_ = Vec2::UnitX();
  if (scene_.trajectory && scene_.trajectory->parts() > 0) {
    const int pi = std::max(0, part() < 0 ? scene_.trajectory->parts() - 1 : part());
    const auto& seg = scene_.trajectory->partPath(pi);
    const Vec2 d = seg.p1 - seg.p0;
    if (d.norm() > 1e-9) dir_ = d.normalized();
  }
  direction_ = new QCPCurve(p->xAxis, p->yAxis);
  direction_->setPen(QPen(referenceColor(), 1.0, Qt::DashLine));
  direction_->setName(tr("reference direction"));
  direction_->setData({0, 1}, {-100 * dir_.x(), 100 * dir_.x()}, {-100 * dir_.y(), 100 * dir_.y()},
                      true);
  for (size_t l = 0; l < scene_.lanes.size(); ++l) {
    if (!scene_.lanes[l].trace) continue;
    auto* c = new QCPCurve(p->xAxis, p->yAxis);
    c->setPen(lanePen(static_cast<int>(l), 1.0));
    c->setName(laneName(static_cast<int>(l)));
    loci_[l] = c;
    if (withData) appendRows(static_cast<int>(l), 0, scene_.lanes[l].trace->size());
  }
  markers_ = new QCPCurve(p->xAxis, p->yAxis);
  markers_->removeFromLegend();
  markers_->setLineStyle(QCPCurve::lsNone);
  markers_->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle,
                                            QPen(QColor(0x20, 0x20, 0x20), 1.2), Qt::white, 6));
}

void VelocityLocusPlot::appendRows(int lane, size_t from, size_t to) {
  if (lane < 0 || lane >= static_cast<int>(loci_.size()) || !loci_[static_cast<size_t>(lane)])
    return;
  const Trace* tr = scene_.lanes[static_cast<size_t>(lane)].trace;
  to = std::min(to, tr->rows.size());
  QVector<double> t, x, y;
  if (from == 0 && tr->rows.size() == to && !scene_.live) {
    // A whole run: simplified to 0.1 mm/s. The part is read once (a combo box lookup per row
    // was 0.6 ms of a redraw).
    const int p = part();
    std::vector<Vec2> pts;
    for (size_t i = 0; i < to; ++i) {
      const Trace::Row& r = tr->rows[i];
      const Vec2 e = velocityError(r);
      if ((p < 0 || static_cast<int>(r[kPart]) == p) && std::isfinite(e.x()) &&
          std::isfinite(e.y()))
        pts.push_back(e);
    }
    pts = simplified(pts, 1e-4);
    for (size_t i = 0; i < pts.size(); ++i) {
      t << static_cast<double>(i);
      x << pts[i].x();
      y << pts[i].y();
    }
    loci_[static_cast<size_t>(lane)]->setData(t, x, y, true);
    return;
  }
  Vec2& last = lastKept_[static_cast<size_t>(lane)];
  for (size_t i = from; i < to; ++i) {
    const Trace::Row& r = tr->rows[i];
    if (!inPart(r)) continue;
    const Vec2 e = velocityError(r);
    if (!std::isfinite(e.x()) || !std::isfinite(e.y())) continue;
    if ((e - last).norm() < kDecimate && i + 1 != to) continue;
    last = e;
    t << r[kT];
    x << e.x();
    y << e.y();
  }
  loci_[static_cast<size_t>(lane)]->addData(t, x, y, true);
}

void VelocityLocusPlot::fitAll() {
  double x0 = -1e-3, x1 = 1e-3, y0 = -1e-3, y1 = 1e-3;
  const std::vector<bool> fit = lanesToFit();
  for (size_t l = 0; l < loci_.size(); ++l) {
    QCPCurve* c = loci_[l];
    if (!c || !c->visible() || !fit[l]) continue;
    for (auto it = c->data()->constBegin(); it != c->data()->constEnd(); ++it) {
      x0 = std::min(x0, it->key);
      x1 = std::max(x1, it->key);
      y0 = std::min(y0, it->value);
      y1 = std::max(y1, it->value);
    }
  }
  const double m = 0.08 * std::max(x1 - x0, y1 - y0);
  fitEqual(plot()->axisRect(), x0 - m, x1 + m, y0 - m, y1 + m);
}

void VelocityLocusPlot::setCursorTime(double t) {
  if (!markers_) return;
  QVector<double> mt, mx, my;
  if (std::isfinite(t)) {
    for (size_t l = 0; l < scene_.lanes.size(); ++l) {
      const long i = rowAt(static_cast<int>(l), t);
      if (i < 0) continue;
      const Trace::Row& r = scene_.lanes[l].trace->rows[static_cast<size_t>(i)];
      if (!inPart(r) || std::abs(r[kT] - t) > 1e-3) continue;
      const Vec2 e = velocityError(r);
      mt << static_cast<double>(l);
      mx << e.x();
      my << e.y();
    }
  }
  markers_->setData(mt, mx, my, true);
  redraw();
}

QString VelocityLocusPlot::cursorText(double x, double y) const {
  const double along = x * dir_.x() + y * dir_.y();
  const double across = -x * dir_.y() + y * dir_.x();
  return tr("Δẋ = (%1, %2) m/s\nalong path %3, across %4 m/s")
      .arg(x, 0, 'f', 4)
      .arg(y, 0, 'f', 4)
      .arg(along, 0, 'f', 4)
      .arg(across, 0, 'f', 4);
}

}  // namespace fivebar::ui
