// Issue #17, items 6 and 8: one clock in the status bar (a pause shows the same time in the
// message and the time label, the end shows the run's end exactly), and why a run stopped (the
// status bar and the legends name the cause: singularity margin, workspace, error grew).
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <QLabel>
#include <QRegularExpression>

#include "core/sim/simulator.hpp"
#include "tests/ui/ui_test_support.h"
#include "ui/model/divergence.h"
#include "ui/model/realtime_runner.h"
#include "ui/plots/plot_panel.h"

namespace fivebar::ui::test {
namespace {

QString timeLabel(MainWindow& w) {
  auto* l = w.findChild<QLabel*>("status_time");
  return l ? l->text() : QString();
}

TEST(RealtimeClock, PauseAndEndShowOneClock) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  w->setSelectedModes({"linear", "awca"});  // modes that run to the end on the paper's set
  ASSERT_TRUE(w.waitCurrent());
  w->setRunMode(MainWindow::RunMode::Realtime);
  RealtimeRunner* rt = w->runner();
  rt->setSpeed(0.5);
  rt->play();
  waitFor([] { return false; }, 250);
  rt->pause();
  QApplication::processEvents();
  const QString clock = QString::number(rt->clock(), 'f', 3);
  const QString end = QString::number(rt->endTime(), 'f', 3);
  ASSERT_GT(rt->clock(), 0.0);
  EXPECT_TRUE(w->runMessage().contains("paused at t = " + clock + " s"))
      << w->runMessage().toStdString() << " vs " << clock.toStdString();
  EXPECT_EQ(timeLabel(*w), "t = " + clock + " / " + end + " s") << "the same clock";

  // To the end at full speed: the end time exactly, in both places.
  rt->setSpeed(0);
  rt->play();
  ASSERT_TRUE(waitFor([&] { return rt->finished(); }, 60000));
  QApplication::processEvents();
  EXPECT_DOUBLE_EQ(rt->clock(), rt->endTime());
  EXPECT_EQ(timeLabel(*w), "t = " + end + " / " + end + " s");
  EXPECT_TRUE(w->runMessage().contains("finished at t = " + end + " s"))
      << w->runMessage().toStdString();
}

TEST(Divergence, CoreReasonsAreClassified) {
  ParamSet p;
  p.saturation.u_max = {15, 15};
  Simulation sing(p, AwMode::Saturated);
  sing.run();
  ASSERT_TRUE(sing.diverged());
  EXPECT_EQ(divergeCause(sing.divergeReason()), DivergeCause::Singularity) << sing.divergeReason();

  ParamSet q;
  q.scenario.builtin = ScenarioKind::Severe;
  q.simulation.diverge_error = 1e-4;  // the least bound: the error grows past it
  Simulation err(q, AwMode::Saturated);
  err.run();
  ASSERT_TRUE(err.diverged());
  EXPECT_EQ(divergeCause(err.divergeReason()), DivergeCause::ErrorGrew) << err.divergeReason();
  EXPECT_TRUE(causeMeaning(DivergeCause::ErrorGrew).contains("unstable"));
  EXPECT_TRUE(causeMeaning(DivergeCause::Singularity).contains("infeasible at this speed"));
  EXPECT_EQ(divergeCause("model plant: the mechanism left its workspace (direct kinematics "
                         "failed)"),
            DivergeCause::Workspace);
  EXPECT_EQ(divergeCause("the controller's output is not finite"), DivergeCause::NotFinite);
}

TEST(Divergence, StatusBarAndLegendsSayWhyEveryModeStopped) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  ParamSet p = w->document()->params();
  p.saturation.u_max = {15, 15};
  w->document()->change(p, "u_max = 15");
  ASSERT_TRUE(w.waitCurrent());
  const auto study = w->currentStudy();
  const QString msg = w->runMessage();
  int diverged = 0;
  for (const ModeRun& run : study->runs) {
    // The linear reference is not limited by u_max; every limited mode overshoots.
    EXPECT_EQ(run.diverged(), run.mode != "linear") << run.mode;
    if (!run.diverged()) continue;
    ++diverged;
    EXPECT_EQ(divergeCause(run.metrics.reason), DivergeCause::Singularity) << run.metrics.reason;
    const QString t = QString::number(run.metrics.t_diverged, 'f', 3);
    EXPECT_TRUE(msg.contains("diverged at t = " + t + " s (singularity margin)"))
        << msg.toStdString();
  }
  EXPECT_EQ(diverged, static_cast<int>(study->runs.size()) - 1) << "every limited mode";
  EXPECT_TRUE(msg.contains("the path is infeasible at this speed")) << msg.toStdString();

  // Each legend names the cause and the time.
  for (const char* id : {"distortion", "actuation"}) {
    QCustomPlot* cp = w->plot(id)->plot();
    int named = 0;
    for (int i = 0; i < cp->plottableCount(); ++i)
      if (cp->plottable(i)->name().contains(
              QRegularExpression(R"(\(diverged: singularity margin at t = \d\.\d{3} s\))")))
        ++named;
    EXPECT_GE(named, diverged) << id;
  }
  // The cursor's readout: one line per curve, the lane's name and its value (the legend's
  // second line, the cause, had split a diverged lane's row in two).
  PlotPanel* dist = w->plot("distortion");
  dist->setCursorTime(0.3);
  QStringList rows;
  for (int i = 0; i < dist->plot()->itemCount(); ++i)
    if (auto* t = qobject_cast<QCPItemText*>(dist->plot()->item(i));
        t && t->visible() && t->text().startsWith("t = "))
      rows = t->text().split('\n').mid(1);
  EXPECT_EQ(rows.size(), static_cast<int>(study->runs.size()));
  for (const QString& row : rows)
    EXPECT_TRUE(row.contains(QRegularExpression(R"(^[A-Za-z][^(]*\s[-+0-9.e]+ mm$)")))
        << row.toStdString();
  dist->setCursorTime(std::nan(""));
}

TEST(RunStatus, AMessageTooLongForTheStatusBarEndsWithAnEllipsis) {
  // The paper's set: "saturated diverged at t = … — error grew: the loop is unstable (…)",
  // cut mid-word at 1280 px before.
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  auto* label = w->findChild<QLabel*>("status_message");
  ASSERT_NE(label, nullptr);
  for (const int width : {1920, 1024}) {
    for (int i = 0; i < 2; ++i) {  // the first stops at the two columns' least width
      w->resize(width, 700);
      waitFor([] { return false; }, 100);
    }
    const QString shown = label->text();
    EXPECT_LE(label->fontMetrics().horizontalAdvance(shown), label->contentsRect().width())
        << width << ": " << shown.toStdString();
    if (label->fontMetrics().horizontalAdvance(w->runMessage()) > label->contentsRect().width())
      EXPECT_TRUE(shown.endsWith(QChar(0x2026))) << width << ": " << shown.toStdString();
    else
      EXPECT_EQ(shown, w->runMessage()) << width;
    EXPECT_TRUE(label->toolTip().startsWith(w->runMessage())) << "the whole message";
  }
  EXPECT_TRUE(label->text().endsWith(QChar(0x2026)))
      << "1024 px is too narrow for it: " << label->text().toStdString() << " in "
      << label->contentsRect().width() << " of " << w->width();
}

TEST(RunStatus, ThePermanentLabelsShowTheirWholeTexts) {
  // Each label of the bar sits in a host without a layout (a new text repaints the label, not
  // the whole bar): a text set before the bar was shown, or a longer one after, must still get
  // its width.
  TestWindow w;
  w->resize(1920, 1080);
  ASSERT_TRUE(w.waitCurrent());
  const auto check = [&](const char* when) {
    waitFor([] { return false; }, 100);  // the layouts posted
    for (const char* name :
         {"status_mode", "status_rtf", "status_time", "status_saturation", "status_verdict"}) {
      auto* l = w->findChild<QLabel*>(name);
      ASSERT_NE(l, nullptr) << name;
      EXPECT_GE(l->width(), l->sizeHint().width())
          << when << ": " << name << " shows \"" << l->text().toStdString() << "\" in "
          << l->width() << " px of " << l->sizeHint().width();
    }
  };
  check("at the start");
  w->setRunMode(MainWindow::RunMode::Realtime);  // longer texts while shown
  check("in real time");
  w->setRunMode(MainWindow::RunMode::Instant);
  ASSERT_TRUE(w.waitCurrent());
  check("instant again");
}

}  // namespace
}  // namespace fivebar::ui::test
