#pragma once
// The studio's status bar: the run message (errors in red), the run mode, the real-time factor,
// the simulated time, the saturated axis of the focus mode and its harmonic-balance verdict.
// It only shows what it is given, and reads the real-time runner's clock.

#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <array>
#include <string>

#include "core/analysis/analysis.hpp"
#include "core/sim/trace.hpp"

class QLabel;
class QStatusBar;

namespace fivebar::ui {

class RealtimeRunner;

class StudioStatusBar : public QObject {
  Q_OBJECT

 public:
  StudioStatusBar(QStatusBar* bar, const RealtimeRunner* runner);

  /// The run message ("4 modes simulated in 23 ms", "saturated diverged at t = ..."); its
  /// tooltip repeats it.
  void setRunMessage(const QString& text, bool error);
  const QString& runMessage() const { return runMessage_; }
  /// Details of the run message for its tooltip.
  void setRunDetails(const QString& text);
  /// A note in the message's place that is no run message ("Simulating 4 modes…").
  void showProgress(const QString& text);

  /// The verdict of eq. (16) for the focus mode, with every mode's in the tooltip.
  void showVerdict(const analysis::AnalysisResult* a, const QString& error,
                   const std::string& focus);
  /// The short verdict: "no limit cycle" when both views agree, else the predicted cycle.
  static QString verdictText(const analysis::AnalysisResult* a, const QString& error,
                             std::string focus);

  /// The saturated axes of the focus mode: live (real time) at the trace's last row, else over
  /// the whole run (Ts: the controller's sample period; `axisTimes`, when given, the times each
  /// axis was saturated, counted as the run went: for a trace decimated for drawing). Null
  /// trace: none.
  void showSaturation(const std::string& focus, const Trace* trace, bool live, double Ts,
                      const std::array<double, 2>* axisTimes = nullptr);
  QString saturation() const;

  /// The real-time factor and frame rate while playing in real time.
  QString realtimeText(bool realtime) const;
  /// After a change of run mode or of play and pause: the mode, the run message (unless it
  /// reports a problem), the real-time factor and, instant, the run's time span (duration 0:
  /// none).
  void showRunState(bool realtime, double duration);
  /// A real-time frame: the real-time factor, the time and the saturation of the focus trace.
  void showFrame(const std::string& focus, const Trace* focusTrace);
  /// The real-time run ended: when it ended, or which lanes diverged.
  void showRealtimeFinished();

 protected:
  /// The message label resized: its text elided again.
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void showClock();
  /// The message (messageText_) in its label, ended by "…" where it is too long for it (a
  /// narrow window cut it mid-word).
  void showMessageText();
  const RealtimeRunner* runner_;
  QElapsedTimer clock_;  // real time: when the labels were last updated
  QString runMessage_;
  QString messageText_;  // the run message or a progress note, whole
  bool runMessageError_ = false;
  QLabel* modeLabel_ = nullptr;
  QLabel* rtfLabel_ = nullptr;
  QLabel* timeLabel_ = nullptr;
  QLabel* satLabel_ = nullptr;
  QLabel* verdictLabel_ = nullptr;
  QLabel* messageLabel_ = nullptr;
};

}  // namespace fivebar::ui
