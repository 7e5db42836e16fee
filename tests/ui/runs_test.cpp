// Instant and real-time runs: newest request wins, diverging runs are shown as diverged while
// the GUI stays responsive, the real-time runner follows the clock and draws per frame.
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <QComboBox>
#include <QSignalSpy>
#include <QTimer>
#include <QUndoStack>
#include <iostream>

#include "core/params/param_json.hpp"
#include "tests/ui/ui_test_support.h"
#include "ui/model/realtime_runner.h"
#include "ui/plots/comparison_plot.h"
#include "ui/plots/nyquist_plot.h"
#include "ui/plots/plot_panel.h"
#include "ui/plots/workspace_plot.h"
#include "ui/widgets/number_editor.h"
#include "ui/widgets/param_panel.h"

namespace fivebar::ui::test {
namespace {

TEST(SimulationWorker, NewestRequestWins) {
  SimulationWorker worker;
  std::vector<StudyPtr> got;
  QObject::connect(&worker, &SimulationWorker::finished, [&](StudyPtr r) { got.push_back(r); });
  ParamSet p;
  unsigned long long last = 0;
  for (int i = 0; i < 6; ++i) {
    p.controller.D = 0.5 + 0.1 * i;
    last = worker.submit(p, {"linear", "saturated", "awcs", "awca"});
  }
  ASSERT_TRUE(waitFor([&] { return !got.empty() && !worker.busy(); }));
  QApplication::processEvents();
  ASSERT_EQ(got.size(), 1u) << "outdated requests are cancelled, never delivered";
  EXPECT_EQ(got.front()->generation, last);
  EXPECT_DOUBLE_EQ(got.front()->params.controller.D, p.controller.D);
  ASSERT_EQ(got.front()->runs.size(), 4u);
  for (const auto& r : got.front()->runs) {
    EXPECT_TRUE(r.error.empty()) << r.error;
    EXPECT_GT(r.trace->size(), 1000u);
  }
  EXPECT_TRUE(got.front()->trajectory != nullptr);
  EXPECT_TRUE(got.front()->boundary != nullptr);
  ASSERT_TRUE(got.front()->analysis != nullptr) << got.front()->analysisError;
  EXPECT_FALSE(got.front()->analysis->loci.empty());
}

TEST(SimulationWorker, ReportsTheFieldOfARefusedSet) {
  SimulationWorker worker;
  StudyPtr got;
  QObject::connect(&worker, &SimulationWorker::finished, [&](StudyPtr r) { got = r; });
  ParamSet p;
  p.anti_windup.T2 = 2 * p.anti_windup.T1;
  worker.submit(p, {"awcs", "awca"});
  ASSERT_TRUE(waitFor([&] { return got != nullptr; }));
  EXPECT_EQ(got->errorField, "anti_windup.T2");
  EXPECT_FALSE(got->error.empty());
}

TEST(Runs, DivergingRunIsShownAsDivergedAndTheGuiStaysResponsive) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  w->setSelectedModes({"linear", "saturated"});
  ASSERT_TRUE(w.waitCurrent());
  waitFor([] { return false; }, 200);  // the previous study's replots are done
  // The severe overload; a fine sample time makes the run long enough to watch the GUI.
  ParamSet p = w->document()->params();
  p.scenario.builtin = ScenarioKind::Severe;
  p.controller.Ts = 2e-5;
  int ticksWhileBusy = 0;
  qint64 maxGap = 0;
  QElapsedTimer sinceTick;
  QTimer timer;
  QObject::connect(&timer, &QTimer::timeout, [&] {
    if (w->worker()->busy()) {
      ++ticksWhileBusy;
      maxGap = std::max(maxGap, sinceTick.elapsed());
    }
    sinceTick.restart();
  });
  timer.start(5);
  sinceTick.start();
  QElapsedTimer clock;
  clock.start();
  w->document()->change(p, "severe, fine sampling");
  ASSERT_TRUE(waitFor([&] { return w->worker()->busy(); }, 5000) || showsCurrent(*w));
  ASSERT_TRUE(w.waitCurrent(60000));
  timer.stop();
  // While the worker simulates, the GUI thread serves its timers.
  EXPECT_GE(ticksWhileBusy, 3) << "run took " << clock.elapsed() << " ms";
  // The longest pause between ticks is printed, not asserted: CI machines are shared.
  std::cout << "longest event-loop pause while the worker ran: " << maxGap << " ms\n";

  const auto study = w->currentStudy();
  const int sat = runIndex(*study, "saturated");
  ASSERT_GE(sat, 0);
  const ModeRun& run = study->runs[static_cast<size_t>(sat)];
  ASSERT_TRUE(run.diverged()) << "saturated on severe diverges";
  EXPECT_NE(run.metrics.reason.find("diverged at t = "), std::string::npos);
  EXPECT_TRUE(w->runMessage().contains("diverged at t = ")) << w->runMessage().toStdString();
  EXPECT_FALSE(study->runs[static_cast<size_t>(runIndex(*study, "linear"))].diverged());

  // The plots say so.
  bool marked = false;
  QCustomPlot* ws = w->workspacePlot()->plot();
  for (int i = 0; i < ws->plottableCount(); ++i)
    marked = marked || ws->plottable(i)->name().contains("diverged: ");
  EXPECT_TRUE(marked) << "the workspace legend names the divergence";
  bool bar = false;
  QCustomPlot* cp = w->comparisonPlot()->plot();
  for (int i = 0; i < cp->plottableCount(); ++i)
    bar = bar || cp->plottable(i)->name().contains("diverged");
  EXPECT_TRUE(bar);
  // The diverged run has no bars; the comparison falls back to a finished mode.
  EXPECT_NE(w->comparisonPlot()->referenceLane(), sat);
}

TEST(Runs, RealtimeRunsToTheEndAndDrawsEveryMode) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  w->setRunMode(MainWindow::RunMode::Realtime);
  RealtimeRunner* rt = w->runner();
  ASSERT_TRUE(rt->configured());
  EXPECT_EQ(rt->lanes().size(), w->selectedModes().size());
  EXPECT_DOUBLE_EQ(rt->simTime(), 0.0);

  // Single steps: one controller sample each.
  rt->stepOnce();
  rt->stepOnce();
  EXPECT_NEAR(rt->simTime(), 2 * w->document()->params().controller.Ts, 1e-12);

  const long replots0 = w->plot("distortion")->replotCount();
  rt->setSpeed(0);  // as fast as possible
  rt->play();
  EXPECT_TRUE(rt->playing());
  ASSERT_TRUE(waitFor([&] { return rt->finished(); }, 60000));
  EXPECT_FALSE(rt->playing());
  QApplication::processEvents();
  EXPECT_NEAR(rt->simTime(), rt->endTime(), 1e-3);
  // Redrawn per frame, not per sample: far fewer replots than samples.
  const long replots = w->plot("distortion")->replotCount() - replots0;
  EXPECT_GT(replots, 0);
  EXPECT_LT(replots, static_cast<long>(rt->lanes().front().sim->trace().size() / 20));
  QCustomPlot* dp = w->plot("distortion")->plot();
  int filled = 0;
  for (int i = 0; i < dp->graphCount(); ++i) filled += dp->graph(i)->data()->size() > 1000;
  EXPECT_EQ(filled, static_cast<int>(w->selectedModes().size()));
  EXPECT_TRUE(w->statusSaturation().contains("AWCA")) << w->statusSaturation().toStdString();

  // Reset: back to t = 0, paused.
  rt->reset();
  EXPECT_DOUBLE_EQ(rt->simTime(), 0.0);
  EXPECT_FALSE(rt->playing());
}

TEST(Runs, RealtimeFollowsTheWallClock) {
  ParamSet p;
  RealtimeRunner rt;
  rt.configure(p, {"awca"});
  rt.setSpeed(0.5);
  QElapsedTimer clock;
  clock.start();
  rt.play();
  waitFor([] { return false; }, 600);
  const double wall = clock.elapsed() * 1e-3;
  rt.pause();
  // Half speed: about half the wall time, allowing for timer start-up and scheduling.
  EXPECT_GT(rt.simTime(), 0.5 * wall * 0.6);
  EXPECT_LT(rt.simTime(), 0.5 * wall * 1.2 + 0.02);
}

TEST(Runs, AnalysisReachesTheNyquistPlotAndTheStatusBar) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  NyquistPlot* ny = w->nyquistPlot();
  ASSERT_NE(ny->analysis(), nullptr);
  EXPECT_GT(ny->plot()->plottableCount(), 4) << "loci, -1/N, markers";
  // AWCA saturates on the paper's scenario: the reached amplitude lies beyond u_max.
  const int awca = runIndex(*w->currentStudy(), "awca");
  ASSERT_GE(awca, 0);
  const double a = ny->reachedAmplitude(awca);
  EXPECT_GT(a, 1.0);
  EXPECT_NEAR(a * ny->analysis()->u_max,
              w->currentStudy()->runs[static_cast<size_t>(awca)].metrics.u_max_abs,
              1e-9 * a * ny->analysis()->u_max);
  EXPECT_TRUE(w->statusVerdict().startsWith("HB AWCA")) << w->statusVerdict().toStdString();
  EXPECT_TRUE(w->statusVerdict().contains("no limit cycle")) << w->statusVerdict().toStdString();
}

TEST(Runs, ModesHaveTheSameColourInEveryPlot) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  for (const char* mode : {"linear", "saturated", "AWCS", "AWCA"}) {
    std::set<QRgb> colours;
    for (PlotPanel* p : w->plots()) {
      if (p->id() == "comparison" || p->id() == "nyquist") continue;
      QCustomPlot* cp = p->plot();
      for (int i = 0; i < cp->plottableCount(); ++i)
        if (cp->plottable(i)->name() == mode ||
            cp->plottable(i)->name().startsWith(QString(mode) + " (diverged"))
          colours.insert(cp->plottable(i)->pen().color().rgb());
    }
    EXPECT_EQ(colours.size(), 1u) << mode;
  }
}

}  // namespace
}  // namespace fivebar::ui::test

namespace fivebar::ui::test {
namespace {

TEST(Runs, TheBulletPlantRunsFromThePlantSelector) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  w->setSelectedModes({"awca"});
  ASSERT_TRUE(w.waitCurrent());
  ParamPanel* panel = w->paramPanel();
  NumberEditor* friction = panel->numberEditor("plant.mismatch.viscous_active");
  ASSERT_NE(friction, nullptr);
  EXPECT_FALSE(friction->isEnabled()) << "friction is the Bullet plant's only";
  QComboBox* plant = panel->choiceEditor("plant.type");
  ASSERT_NE(plant, nullptr);
  const int bullet = plant->findData("bullet");
  ASSERT_GE(bullet, 0);
  plant->setCurrentIndex(bullet);
  emit plant->activated(bullet);
  EXPECT_EQ(w->document()->params().plant.type, PlantType::Bullet);
  EXPECT_TRUE(friction->isEnabled());
  ASSERT_TRUE(w.waitCurrent(60000));
  const ModeRun& run = w->currentStudy()->runs.front();
  EXPECT_TRUE(run.error.empty()) << run.error;
  EXPECT_FALSE(run.diverged()) << run.metrics.reason;
  EXPECT_GT(run.trace->size(), 1000u);
  EXPECT_FALSE(panel->hasError("plant.type"));
}

}  // namespace
}  // namespace fivebar::ui::test

namespace fivebar::ui::test {
namespace {

TEST(Runs, APlantThatRefusesTheSetIsShownWhereItIs) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  w->setSelectedModes({"awcs", "awca"});
  // The panel accepts crank masses 0 (the model plant can do without them); the Bullet plant
  // refuses massless cranks: the run reports it on the field, the studio carries on.
  ParamSet p = w->document()->params();
  p.plant.type = PlantType::Bullet;
  p.plant.mismatch.crank_mass_scale = 0;
  w->document()->change(p, "massless cranks on Bullet");
  ASSERT_TRUE(w.waitCurrent(60000));
  const auto study = w->currentStudy();
  ASSERT_FALSE(study->error.empty()) << "every mode refused for the same reason";
  EXPECT_TRUE(w->paramPanel()->hasError("plant.mismatch.crank_mass_scale"))
      << w->paramPanel()->errorText("plant.mismatch.crank_mass_scale").toStdString();
  EXPECT_FALSE(w->runMessage().isEmpty());
  // A valid set again clears the mark.
  w->document()->undoStack()->undo();
  ASSERT_TRUE(w.waitCurrent(60000));
  EXPECT_TRUE(w->currentStudy()->error.empty());
  EXPECT_FALSE(w->paramPanel()->hasError("plant.mismatch.crank_mass_scale"));
}

}  // namespace
}  // namespace fivebar::ui::test
