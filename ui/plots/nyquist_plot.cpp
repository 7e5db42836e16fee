#include "ui/plots/nyquist_plot.h"

#include <qcustomplot.h>
#include <QCheckBox>
#include <QHBoxLayout>
#include <QMap>
#include <algorithm>

#include "ui/model/mode_style.h"

namespace fivebar::ui {
namespace {

constexpr double kClip = 1e3;  // locus points farther out are not drawn
// Point sizes at scale 1: the caption (the verdicts), the u^/u_max ticks on -1/N and the
// label of the amplitude reached.
constexpr int kCaptionPt = 8, kDfTickPt = 7, kReachedPt = 7;
constexpr double kMaxGrow = 1.6;  // the most the texts grow

QString modeName(AwMode m) {
  return modeLabel(m);
}

double minusInvN(double uhatRel) {
  return -1.0 / analysis::describingFunction(std::max(1.0, uhatRel));
}

}  // namespace

NyquistPlot::NyquistPlot(QWidget* parent)
    : PlotPanel("nyquist", tr("Nyquist plot / harmonic balance (Fig. 6, eq. 16)"), parent) {
  QCustomPlot* p = plot();
  p->xAxis->setLabel(tr("Re [–]"));
  p->yAxis->setLabel(tr("Im [–]"));
  setEqualAxes(p->axisRect());
  caption_ = new QCPTextElement(p, QString(), QFont(font().family(), kCaptionPt));
  caption_->setTextFlags(Qt::AlignLeft | Qt::AlignVCenter);
  caption_->setTextColor(QColor(0x30, 0x30, 0x30));
  caption_->setMargins(QMargins(8, 2, 8, 2));
  p->plotLayout()->addElement(1, 0, caption_);
  p->plotLayout()->setRowStretchFactor(1, 0.001);
  connect(p, &QCustomPlot::beforeReplot, this, &NyquistPlot::layoutTexts);
  setLegendOnTop();
  velocity_ = new QCheckBox(tr("velocity view"), this);
  velocity_->setChecked(true);
  velocity_->setToolTip(
      tr("-L_v(jω) around the saturation with the velocity loop only (the paper's Fig. 6)"));
  full_ = new QCheckBox(tr("full view"), this);
  full_->setChecked(true);
  full_->setToolTip(tr("-L_v(jω) with the position loop K_pos closed as well (dotted)"));
  sampled_ = new QCheckBox(tr("sampled"), this);
  sampled_->setToolTip(
      tr("The sampled loci, z = e^{jωTs}: the controller's discrete filters and the plant by "
         "zero-order hold"));
  header()->insertWidget(0, velocity_);
  header()->insertWidget(1, full_);
  header()->insertWidget(2, sampled_);
  for (QCheckBox* c : {velocity_, full_})
    connect(c, &QCheckBox::toggled, this, [this] {
      rebuild();
      redraw();
    });
  connect(sampled_, &QCheckBox::toggled, this, [this](bool on) {
    rebuild();
    redraw();
    emit sampledLociToggled(on);
  });
}

bool NyquistPlot::sampledLoci() const {
  return sampled_->isChecked();
}

bool NyquistPlot::changedByFrame() const {
  // Only the markers of the reached amplitude move, and only while it grows.
  const bool changed = rebuilt_;
  rebuilt_ = false;
  return changed;
}

void NyquistPlot::setScene(const PlotScene& scene) {
  PlotPanel::setScene(scene);
  reached_.assign(scene.lanes.size(), nan());
  rebuild();
}

void NyquistPlot::setAnalysis(std::shared_ptr<const analysis::AnalysisResult> a,
                              const QString& error, bool rebuildNow) {
  analysis_ = std::move(a);
  error_ = error;
  if (rebuildNow) rebuild();
}

double NyquistPlot::reachedAmplitude(int lane) const {
  if (!analysis_ || lane < 0 || lane >= static_cast<int>(reached_.size()) ||
      !(analysis_->u_max > 0))
    return nan();
  return reached_[static_cast<size_t>(lane)] / analysis_->u_max;
}

void NyquistPlot::appendRows(int lane, size_t from, size_t to) {
  if (lane < 0 || lane >= static_cast<int>(reached_.size())) return;
  const Trace* tr = scene_.lanes[static_cast<size_t>(lane)].trace;
  if (!tr) return;
  to = std::min(to, tr->rows.size());
  double m = reached_[static_cast<size_t>(lane)];
  if (!std::isfinite(m)) m = 0;
  for (size_t i = from; i < to; ++i) {
    const double u = std::max(std::abs(tr->rows[i][kUx]), std::abs(tr->rows[i][kUy]));
    if (std::isfinite(u)) m = std::max(m, u);
  }
  if (to > from) reached_[static_cast<size_t>(lane)] = m;
  // A finished lane's whole run (a study): its marker drawn once its lanes are finished
  // (laneFinished), not once per lane.
  if (scene_.lanes[static_cast<size_t>(lane)].finished) return;
  // Redraw the markers when the amplitude moved visibly (0.5 %).
  const double shown =
      lane < static_cast<int>(drawn_.size()) ? drawn_[static_cast<size_t>(lane)] : nan();
  if (!std::isfinite(shown) || std::abs(m - shown) > 5e-3 * std::max(1e-9, shown)) updateMarkers();
}

void NyquistPlot::laneFinished(int) {
  // Real time: at every lane's end, as before; a study's lanes: once, when the markers do not
  // show the amplitudes their runs reached (NaN, no run, as NaN).
  const bool shown =
      std::equal(drawn_.begin(), drawn_.end(), reached_.begin(), reached_.end(),
                 [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); });
  if (scene_.live || !shown) updateMarkers();
}

void NyquistPlot::rebuild() {
  rebuilt_ = true;
  QCustomPlot* p = plot();
  p->clearPlottables();
  p->clearItems();
  PlotPanel::setScene(scene_);
  loci_.clear();
  reachedCurve_ = nullptr;
  caption_->setText(QString());
  captionRaw_.clear();
  if (!analysis_) {
    auto* t = new QCPItemText(p);
    t->position->setType(QCPItemPosition::ptAxisRectRatio);
    t->position->setCoords(0.5, 0.5);
    t->setFont(QFont(font().family(), 9));
    t->setColor(error_.isEmpty() ? QColor(90, 90, 90) : QColor(0xb0, 0, 0));
    t->setText(error_.isEmpty() ? tr("analysis running…") : tr("analysis failed:\n%1").arg(error_));
    return;
  }
  const analysis::AnalysisResult& a = *analysis_;
  bool haveSampled = false;
  for (const auto& l : a.loci) haveSampled = haveSampled || l.sampled;
  const bool sampled = sampled_->isChecked() && haveSampled;

  // -1/N(u^): the negative real axis from -1 to -inf.
  auto* df = new QCPCurve(p->xAxis, p->yAxis);
  df->setPen(QPen(QColor(0x10, 0x10, 0x10), 3.0));
  df->setName(tr("−1/N(û) (ticks: û/uₘₐₓ)"));
  {
    // A straight line: its two ends suffice.
    QVector<double> t, x, y;
    if (!a.df.value.empty()) {
      t << a.df.uhat_rel.front() << a.df.uhat_rel.back();
      x << a.df.value.front().real() << std::max(-kClip, a.df.value.back().real());
      y << 0.0 << 0.0;
    }
    df->setData(t, x, y, true);
  }
  // Ticks of u^/u_max along -1/N.
  for (double r : {1.0, 2.0, 3.0, 5.0, 10.0}) {
    const double x = minusInvN(r);
    auto* tick = new QCPItemLine(p);
    tick->start->setCoords(x, -0.04);
    tick->end->setCoords(x, 0.04);
    tick->setPen(QPen(QColor(0x10, 0x10, 0x10), 1.2));
    auto* label = new QCPItemText(p);
    label->position->setCoords(x, -0.06);
    label->setPositionAlignment(Qt::AlignTop | Qt::AlignHCenter);
    label->setFont(QFont(font().family(), kDfTickPt));
    label->setProperty("dfTick", true);  // layoutTexts() scales its font
    label->setColor(QColor(0x30, 0x30, 0x30));
    label->setText(QString::number(r));
    label->setClipToAxisRect(true);
  }

  // The loci: velocity view solid, full view dotted; one legend entry per mode.
  std::vector<AwMode> legendDone;
  for (const auto& l : a.loci) {
    if (l.sampled != sampled) continue;
    const bool vel = l.view == "velocity";
    if ((vel && !velocity_->isChecked()) || (!vel && !full_->isChecked())) continue;
    auto* c = new QCPCurve(p->xAxis, p->yAxis);
    QPen pen(modeColor(l.mode), 1.0, vel ? Qt::SolidLine : Qt::DotLine);
    c->setPen(pen);
    c->setName(modeName(l.mode));
    c->setProperty("view", QString::fromStdString(l.view));
    c->setProperty("mode", QString::fromStdString(name(l.mode)));
    QVector<double> t, x, y;
    for (size_t i = 0; i < l.w.size(); ++i) {
      const cplx z = l.value[i];
      if (!std::isfinite(z.real()) || !std::isfinite(z.imag()) || std::abs(z) > kClip) continue;
      t << l.w[i];
      x << z.real();
      y << z.imag();
    }
    c->setData(t, x, y, true);
    if (std::find(legendDone.begin(), legendDone.end(), l.mode) != legendDone.end() || !vel)
      c->removeFromLegend();
    else
      legendDone.push_back(l.mode);
    loci_.push_back(c);
  }

  // Intersections of eq. (16).
  auto* stable = new QCPCurve(p->xAxis, p->yAxis);
  stable->setLineStyle(QCPCurve::lsNone);
  stable->setScatterStyle(
      QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(Qt::black, 1.5), Qt::black, 9));
  stable->removeFromLegend();
  auto* unstable = new QCPCurve(p->xAxis, p->yAxis);
  unstable->setLineStyle(QCPCurve::lsNone);
  unstable->setScatterStyle(
      QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(Qt::black, 1.5), Qt::white, 9));
  unstable->removeFromLegend();
  QVector<double> st, sx, sy, ut, ux, uy;
  // The verdicts, grouped by view and outcome: "full: limit cycle ... — linear, saturated".
  QStringList lines;
  for (const char* view : {"velocity", "full"}) {
    const bool vel = std::string(view) == "velocity";
    if ((vel && !velocity_->isChecked()) || (!vel && !full_->isChecked())) continue;
    QStringList outcomes;  // in order of first appearance
    QMap<QString, QStringList> modes;
    for (const auto& v : a.verdicts) {
      if (v.sampled != sampled || v.view != view) continue;
      QString outcome;
      if (!v.applicable)
        outcome = tr("not applicable");
      else if (!v.limit_cycle)
        outcome = tr("no limit cycle");
      else {
        QStringList cycles;
        for (const auto& is : v.intersections)
          cycles << tr("%1 limit cycle ω = %2 rad/s, û = %3 uₘₐₓ")
                        .arg(is.stable ? tr("● stable") : tr("○ unstable"))
                        .arg(is.w, 0, 'f', 0)
                        .arg(is.uhat_rel, 0, 'f', 2);
        outcome = cycles.join("; ");
      }
      for (const auto& is : v.intersections) {
        (is.stable ? st : ut) << is.w;
        (is.stable ? sx : ux) << is.point.real();
        (is.stable ? sy : uy) << is.point.imag();
      }
      if (!modes.contains(outcome)) outcomes << outcome;
      modes[outcome] << modeName(v.mode);
    }
    for (const QString& o : outcomes)
      lines << QStringLiteral("%1: %2 (%3)").arg(QString::fromLatin1(view), o, modes[o].join(", "));
  }
  captionRaw_ = tr("Harmonic balance, eq. (16)%1; dotted loci: full view\n")
                    .arg(sampled ? tr(", sampled loci") : QString()) +
                lines.join('\n');
  caption_->setText(captionRaw_);
  stable->setData(st, sx, sy, true);
  unstable->setData(ut, ux, uy, true);
  updateMarkers();
}

void NyquistPlot::updateMarkers() {
  drawn_ = reached_;
  rebuilt_ = true;
  if (!analysis_) return;
  QCustomPlot* p = plot();
  // One marker per lane on -1/N at the amplitude its run reached.
  for (int i = p->plottableCount() - 1; i >= 0; --i)
    if (p->plottable(i)->property("reached").toBool()) p->removePlottable(i);
  for (int i = p->itemCount() - 1; i >= 0; --i)
    if (p->item(i)->property("reached").toBool()) p->removeItem(i);
  bool legend = false;
  for (size_t l = 0; l < scene_.lanes.size(); ++l) {
    const double a = reachedAmplitude(static_cast<int>(l));
    if (!std::isfinite(a)) continue;
    auto* c = new QCPCurve(p->xAxis, p->yAxis);
    c->setProperty("reached", true);
    c->setLineStyle(QCPCurve::lsNone);
    c->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssDiamond,
                                       QPen(scene_.lanes[l].color.darker(140), 1.2),
                                       scene_.lanes[l].color, 11));
    const double x = std::max(-kClip, minusInvN(std::min(a, 1e4)));
    c->setData({static_cast<double>(l)}, {x}, {0.0}, true);
    c->setName(tr("û reached by the run"));
    if (legend) c->removeFromLegend();
    legend = true;
    if (static_cast<int>(l) == scene_.focusLane) {
      auto* label = new QCPItemText(p);
      label->setProperty("reached", true);
      label->position->setCoords(x, 0.09);
      label->setPositionAlignment(Qt::AlignBottom | Qt::AlignHCenter);
      label->setProperty("x", x);  // layoutTexts() keeps it inside the axis rect
      label->setFont(QFont(font().family(), kReachedPt, QFont::Bold));
      label->setColor(scene_.lanes[l].color.darker(130));
      label->setText(a <= 1.0 ? tr("%1: not saturated").arg(scene_.lanes[l].label)
                              : tr("%1: û = %2 uₘₐₓ").arg(scene_.lanes[l].label).arg(a, 0, 'f', 2));
      label->setClipToAxisRect(true);
    }
  }
}

void NyquistPlot::layoutTexts() {
  QCustomPlot* p = plot();
  // Every text grows with the plot (a floated, enlarged Nyquist), by its smaller side: a wide,
  // low plot keeps its fonts.
  const double grow = std::clamp(std::min(p->height() / 420.0, p->width() / 560.0), 1.0, kMaxGrow);
  setFontScale(grow);
  const auto scaled = [grow](const QFont& f, int pt) { return withPointSize(f, pt * grow); };
  const QFont cf = scaled(caption_->font(), kCaptionPt);
  if (cf != caption_->font()) caption_->setFont(cf);
  // Wrapped at spaces to the plot's width (continuation lines indented).
  const QFontMetrics fm(cf);
  const int maxW = std::max(120, p->width() - 24);
  QStringList out;
  for (const QString& line : captionRaw_.split('\n')) {
    QString cur;
    for (const QString& word : line.split(' ')) {
      const QString next = cur.isEmpty() ? word : cur + ' ' + word;
      if (!cur.isEmpty() && fm.horizontalAdvance(next) > maxW) {
        out << cur;
        cur = QStringLiteral("    ") + word;
      } else {
        cur = next;
      }
    }
    out << cur;
  }
  const QString wrapped = captionRaw_.isEmpty() ? QString() : out.join('\n');
  if (caption_->text() != wrapped) caption_->setText(wrapped);
  const QRect r = p->axisRect()->rect();
  for (int i = 0; i < p->itemCount(); ++i) {
    auto* t = qobject_cast<QCPItemText*>(p->item(i));
    if (t && t->property("dfTick").toBool()) t->setFont(scaled(t->font(), kDfTickPt));
    if (!t || !t->property("reached").toBool() || !t->property("x").isValid()) continue;
    const QFont f = scaled(t->font(), kReachedPt);
    t->setFont(f);
    const double x = t->property("x").toDouble();
    const double px = p->xAxis->coordToPixel(x);
    const double half = QFontMetrics(f).horizontalAdvance(t->text()) / 2.0 + 4;
    const double y = t->position->coords().y();
    if (r.width() > 0 && px - half < r.left()) {
      t->setPositionAlignment(Qt::AlignBottom | Qt::AlignLeft);
      t->position->setCoords(p->xAxis->pixelToCoord(r.left() + 3), y);
    } else if (r.width() > 0 && px + half > r.right()) {
      t->setPositionAlignment(Qt::AlignBottom | Qt::AlignRight);
      t->position->setCoords(p->xAxis->pixelToCoord(r.right() - 3), y);
    } else {
      t->setPositionAlignment(Qt::AlignBottom | Qt::AlignHCenter);
      t->position->setCoords(x, y);
    }
  }
}

void NyquistPlot::fitAll() {
  double x0 = -2.2, x1 = 0.8, y0 = -1.4, y1 = 1.4;
  if (analysis_) {
    for (const auto& v : analysis_->verdicts)
      for (const auto& is : v.intersections) {
        x0 = std::min(x0, is.point.real() - 0.4);
        y1 = std::max(y1, is.point.imag() + 0.8);
      }
    for (size_t l = 0; l < scene_.lanes.size(); ++l) {
      const double a = reachedAmplitude(static_cast<int>(l));
      if (std::isfinite(a) && a < 20) x0 = std::min(x0, minusInvN(a) - 0.4);
    }
  }
  fitEqual(plot()->axisRect(), x0, x1, y0, y1);
}

QString NyquistPlot::cursorText(double x, double y) const {
  QString text = tr("Re = %1, Im = %2").arg(x, 0, 'f', 3).arg(y, 0, 'f', 3);
  // The nearest locus point: its mode, view and frequency.
  QCPAxis* xa = plot()->xAxis;
  QCPAxis* ya = plot()->yAxis;
  const double px = xa->coordToPixel(x), py = ya->coordToPixel(y);
  double best = 12;  // pixels
  QString near;
  for (const QCPCurve* c : loci_) {
    if (!c->visible()) continue;
    for (auto it = c->data()->constBegin(); it != c->data()->constEnd(); ++it) {
      const double d = std::hypot(xa->coordToPixel(it->key) - px, ya->coordToPixel(it->value) - py);
      if (d < best) {
        best = d;
        near = tr("%1, %2 view: ω = %3 rad/s")
                   .arg(modeLabel(c->property("mode").toString().toStdString()),
                        c->property("view").toString())
                   .arg(it->t, 0, 'f', 1);
      }
    }
  }
  if (!near.isEmpty()) text += "\n" + near;
  if (x <= -1 && std::abs(y) < 0.05 && analysis_) {
    const double n = -1.0 / x;
    text += tr("\n−1/N: û = %1 u_max").arg(analysis::describingFunctionInverse(n), 0, 'f', 2);
  }
  return text;
}

}  // namespace fivebar::ui
