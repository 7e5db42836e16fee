#include "ui/widgets/studio_status_bar.h"

#include <QEvent>
#include <QLabel>
#include <QStatusBar>
#include <QStringList>
#include <QWidget>
#include <cmath>
#include <utility>

#include "core/sim/metrics.hpp"
#include "ui/model/divergence.h"
#include "ui/model/mode_style.h"
#include "ui/model/realtime_runner.h"

namespace fivebar::ui {
namespace {

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

QString formatTime(double t) {
  return QString::number(t, 'f', 3);
}

/// Holds one label of the bar, without a layout of its own. A label in QStatusBar's layout
/// asks the bar for a new layout at each new text, and QStatusBar answers every such request by
/// repainting all of itself (each label, the size grip and the window beneath it): twice per
/// study. Here a new text repaints the label; the bar is asked for a new layout only when the
/// label's size hints changed.
class LabelHost final : public QWidget {
 public:
  LabelHost(QLabel* label, QWidget* parent) : QWidget(parent), label_(label) {
    label->setParent(this);
    setSizePolicy(label->sizePolicy());
    hints_ = hints();
  }
  QSize sizeHint() const override { return label_->sizeHint().expandedTo(label_->minimumSize()); }
  QSize minimumSizeHint() const override {
    return label_->minimumSizeHint().expandedTo(label_->minimumSize());
  }

 protected:
  bool event(QEvent* e) override {
    if (e->type() == QEvent::LayoutRequest) {  // the label's updateGeometry (a new text)
      if (hints() != hints_) {
        hints_ = hints();
        updateGeometry();
      }
      return true;
    }
    return QWidget::event(e);
  }
  void resizeEvent(QResizeEvent*) override { label_->setGeometry(rect()); }
  /// A hidden label does not ask for a layout when its text changes: the texts set before the
  /// bar was shown are laid out when it is.
  void showEvent(QShowEvent* e) override {
    QWidget::showEvent(e);
    hints_ = hints();
    updateGeometry();
  }

 private:
  /// The hints the bar's layout reads (none of a direction the size policy ignores).
  std::pair<QSize, QSize> hints() const {
    QSize h = sizeHint(), m = minimumSizeHint();
    if (sizePolicy().horizontalPolicy() & QSizePolicy::IgnoreFlag) {
      h.setWidth(0);
      m.setWidth(label_->minimumWidth());
    }
    if (sizePolicy().verticalPolicy() & QSizePolicy::IgnoreFlag) {
      h.setHeight(0);
      m.setHeight(label_->minimumHeight());
    }
    return {h, m};
  }
  QLabel* label_;
  std::pair<QSize, QSize> hints_;
};

}  // namespace

StudioStatusBar::StudioStatusBar(QStatusBar* bar, const RealtimeRunner* runner)
    : QObject(bar), runner_(runner) {
  messageLabel_ = new QLabel(bar);
  messageLabel_->setObjectName("status_message");
  messageLabel_->setMinimumWidth(200);
  // It takes the bar's free width whatever its text: a new message repaints the label, it does
  // not lay out the bar again (which would repaint all of it at every study; LabelHost).
  messageLabel_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  messageLabel_->setTextFormat(Qt::PlainText);
  bar->addWidget(new LabelHost(messageLabel_, bar), 1);
  messageLabel_->installEventFilter(this);
  const auto add = [bar](const QString& name, const QString& tip) {
    auto* l = new QLabel(bar);
    l->setObjectName(name);
    l->setToolTip(tip);
    l->setFrameShape(QFrame::StyledPanel);
    l->setContentsMargins(4, 0, 4, 0);
    l->setMinimumWidth(40);  // a narrow window cuts the texts, it is not widened by them
    bar->addPermanentWidget(new LabelHost(l, bar));
    return l;
  };
  modeLabel_ = add("status_mode", tr("Run mode"));
  rtfLabel_ =
      add("status_rtf", tr("Real-time factor: simulated time per wall-clock time (measured)"));
  timeLabel_ = add("status_time", tr("Simulated time"));
  satLabel_ = add("status_saturation",
                  tr("Saturated axis of the focus mode: |u_i| > u_max,i (and k, the axis AWCA "
                     "schedules on)"));
  verdictLabel_ = add("status_verdict", tr("Harmonic balance, eq. (16), of the focus mode"));
}

void StudioStatusBar::setRunMessage(const QString& text, bool error) {
  runMessage_ = text;
  runMessageError_ = error;
  messageText_ = text;
  showMessageText();
  messageLabel_->setToolTip(text);
  // A style sheet set again polishes the label again: only when the colour changes.
  const QString sheet = error ? QStringLiteral("color: #b00000;") : QString();
  if (messageLabel_->styleSheet() != sheet) messageLabel_->setStyleSheet(sheet);
}

void StudioStatusBar::setRunDetails(const QString& text) {
  messageLabel_->setToolTip(runMessage_ + QStringLiteral("\n\n") + text);
}

void StudioStatusBar::showMessageText() {
  const int room = messageLabel_->contentsRect().width();
  messageLabel_->setText(
      room > 0 ? messageLabel_->fontMetrics().elidedText(messageText_, Qt::ElideRight, room)
               : messageText_);
}

bool StudioStatusBar::eventFilter(QObject* watched, QEvent* event) {
  if (watched == messageLabel_ && event->type() == QEvent::Resize) showMessageText();
  return QObject::eventFilter(watched, event);
}

void StudioStatusBar::showProgress(const QString& text) {
  messageText_ = text;
  showMessageText();
}

void StudioStatusBar::showVerdict(const analysis::AnalysisResult* a, const QString& error,
                                  const std::string& focus) {
  verdictLabel_->setText(verdictText(a, error, focus));
  QStringList tips;
  if (a)
    for (const auto& vd : a->verdicts)
      if (!vd.sampled)
        tips << QStringLiteral("%1, %2 view: %3").arg(modeLabel(vd.mode), q(vd.view), q(vd.text));
  if (!error.isEmpty()) tips << error;
  verdictLabel_->setToolTip(tr("Harmonic balance, eq. (16):\n") + tips.join('\n'));
}

QString StudioStatusBar::verdictText(const analysis::AnalysisResult* a, const QString& error,
                                     std::string focus) {
  if (!a) return error.isEmpty() ? tr("HB: —") : tr("HB: analysis failed");
  bool present = false;
  for (const auto& v : a->verdicts) present = present || name(v.mode) == focus;
  if (!present && !a->verdicts.empty()) focus = name(a->verdicts.front().mode);
  // Short: "no limit cycle" when both views agree, else the predicted cycle (details: tooltip).
  QStringList margins, cycles;
  for (const auto& v : a->verdicts) {
    if (name(v.mode) != focus || v.sampled || !v.applicable) continue;
    if (!v.limit_cycle) {
      margins << QString::number(v.margin, 'f', 2);
    } else {
      const auto& is = v.intersections.front();
      cycles << tr("%1: ω = %2 rad/s, û = %3 u_max, %4")
                    .arg(q(v.view))
                    .arg(is.w, 0, 'f', 0)
                    .arg(is.uhat_rel, 0, 'f', 2)
                    .arg(is.stable ? tr("stable") : tr("unstable"));
    }
  }
  if (cycles.isEmpty() && margins.isEmpty())
    return tr("HB %1: not applicable").arg(modeLabel(focus));
  if (cycles.isEmpty())
    return tr("HB %1: no limit cycle (margin %2)").arg(modeLabel(focus), margins.join(" / "));
  return tr("HB %1: limit cycle %2").arg(modeLabel(focus), cycles.join("; "));
}

void StudioStatusBar::showSaturation(const std::string& focus, const Trace* trace, bool live,
                                     double Ts, const std::array<double, 2>* axisTimes) {
  QString text = tr("sat: —");
  if (trace && !trace->rows.empty()) {
    const QString axisName[2] = {QStringLiteral("x"), QStringLiteral("y")};
    if (live) {
      const Trace::Row& r = trace->rows.back();
      QStringList axes;
      if (std::abs(r[kUx]) > r[kUmaxX]) axes << axisName[0];
      if (std::abs(r[kUy]) > r[kUmaxY]) axes << axisName[1];
      const int k = static_cast<int>(r[kK]);
      text = axes.isEmpty() ? tr("%1 not saturated").arg(modeLabel(focus))
                            : tr("%1 saturated: %2").arg(modeLabel(focus), axes.join('+'));
      if (k >= 0) text += tr(" · k = %1").arg(axisName[k & 1]);
    } else {
      const auto ts = axisTimes ? *axisTimes : axisSaturationTime(*trace, Ts);
      text = (ts[0] == 0 && ts[1] == 0) ? tr("%1 never saturated").arg(modeLabel(focus))
                                        : tr("%1 saturated x %2 ms, y %3 ms")
                                              .arg(modeLabel(focus))
                                              .arg(ts[0] * 1e3, 0, 'f', 0)
                                              .arg(ts[1] * 1e3, 0, 'f', 0);
    }
  }
  satLabel_->setText(text);
}

QString StudioStatusBar::saturation() const {
  return satLabel_->text();
}

QString StudioStatusBar::realtimeText(bool realtime) const {
  if (!realtime) return tr("RTF —");
  if (!runner_->playing()) return tr("RTF — (paused)");
  return tr("RTF %1× · %2 fps")
      .arg(runner_->realTimeFactor(), 0, 'f', 2)
      .arg(runner_->frameRate(), 0, 'f', 0);
}

void StudioStatusBar::showRunState(bool realtime, double duration) {
  const bool playing = runner_->playing();
  modeLabel_->setText(realtime ? (playing ? tr("Real time ▶") : tr("Real time ❚❚"))
                               : tr("Instant"));
  // The run message follows play and pause unless it reports a problem.
  if (realtime && !runMessageError_ && !runner_->finished()) {
    const double s = runner_->speed();
    setRunMessage(playing ? tr("Real time: playing at %1")
                                .arg(s > 0 ? QString::number(s) + "×" : tr("full speed"))
                          : tr("Real time: paused at t = %1 s (Space plays, . steps)")
                                .arg(formatTime(runner_->clock())),
                  false);
  }
  rtfLabel_->setText(realtimeText(realtime));
  if (realtime) showClock();
  if (!realtime)
    timeLabel_->setText(duration > 0 ? tr("t = 0 … %1 s").arg(formatTime(duration)) : tr("t = —"));
}

void StudioStatusBar::showFrame(const std::string& focus, const Trace* focusTrace) {
  // At 10 Hz: the labels are text to lay out, and nobody reads 60 Hz.
  if (clock_.isValid() && clock_.elapsed() < 100 && runner_->playing()) return;
  clock_.start();
  rtfLabel_->setText(realtimeText(true));
  showClock();
  showSaturation(focus, focusTrace, true, 0.0);
}

void StudioStatusBar::showClock() {
  timeLabel_->setText(
      tr("t = %1 / %2 s").arg(formatTime(runner_->clock()), formatTime(runner_->endTime())));
}

void StudioStatusBar::showRealtimeFinished() {
  showClock();
  std::vector<std::pair<QString, Metrics>> runs;
  QStringList details;
  for (const auto& l : runner_->lanes())
    if (l.sim && l.sim->diverged()) {
      runs.emplace_back(modeLabel(l.mode), l.sim->metrics());
      details << modeLabel(l.mode) + ": " + q(l.sim->divergeReason());
    }
  const QString why = divergenceMessage(runs);  // why each run stopped
  setRunMessage(why.isEmpty()
                    ? tr("Real-time run finished at t = %1 s").arg(formatTime(runner_->clock()))
                    : why,
                !why.isEmpty());
  if (!details.isEmpty()) setRunDetails(details.join('\n'));
}

}  // namespace fivebar::ui
