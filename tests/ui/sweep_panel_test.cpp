// The Sweep panel (issue #18): 1-D and 2-D sweeps fill the plot, Cancel stops a sweep within
// 100 ms and keeps the points done, clicking a point applies it as one undo step, flat
// directions are said (T1) and not said where there are none (T2), the absolute-metrics table
// carries units, and the event loop keeps turning during a sweep.
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <QCheckBox>
#include <QComboBox>
#include <QElapsedTimer>
#include <QFile>
#include <QLineEdit>
#include <QPushButton>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QUndoStack>
#include <cmath>

#include <QTableWidget>
#include "core/params/presets.hpp"
#include "core/params/schema.hpp"
#include "ui/model/studio_document.h"
#include "ui/model/sweep_worker.h"
#include "ui/plots/sweep_plot.h"
#include "ui/widgets/metrics_table.h"
#include "ui/widgets/sweep_panel.h"
#include "ui/widgets/tune_dialog.h"
#include "ui_test_support.h"

namespace fivebar::ui {
namespace {

/// A short closed loop: the first 0.25 s of the paper scenario (1 000 samples at 4 kHz).
ParamSet shortSet(double tEnd = 0.25) {
  ParamSet p;
  p.simulation.t_end = tEnd;
  return p;
}

struct Panel {
  StudioDocument doc;
  std::unique_ptr<SweepPanel> panel;
  explicit Panel(const ParamSet& p = shortSet()) {
    doc.reset(p);
    panel = std::make_unique<SweepPanel>(&doc);
    panel->resize(1000, 700);
    panel->show();
  }
  /// Starts the sweep and runs the event loop until it finished.
  SweepRunPtr sweep(int timeoutMs = 120000) {
    SweepRunPtr got;
    QObject ctx;
    QObject::connect(panel.get(), &SweepPanel::sweepFinished, &ctx,
                     [&](SweepRunPtr r) { got = std::move(r); });
    QString err;
    EXPECT_TRUE(panel->startSweep(&err)) << err.toStdString();
    EXPECT_TRUE(test::waitFor([&] { return got != nullptr; }, timeoutMs));
    return got;
  }
};

TEST(SweepPanel, OneDimensionalSweepFillsTheLine) {
  Panel t;
  t.panel->setAxis(0, "anti_windup.T2", 0.5e-3, 5e-3, 5, true);
  t.panel->setSecondAxis(false);
  t.panel->setMode("awca");
  t.panel->setMetric("d_max");
  const SweepRunPtr run = t.sweep();
  ASSERT_TRUE(run);
  EXPECT_FALSE(run->result.cancelled);
  EXPECT_EQ(run->result.points, 5u);
  EXPECT_EQ(run->result.rows.size(), 5u);
  SweepPlot* plot = t.panel->sweepPlot();
  EXPECT_EQ(plot->run(), run);
  EXPECT_EQ(plot->drawnPoints() + plot->hatchedPoints(), 5);
  EXPECT_EQ(t.panel->results().size(), 1u);
  // Hovering a point shows its metrics with their units.
  const QString text = plot->pointText(2);
  EXPECT_TRUE(text.contains("anti_windup.T2 = ")) << text.toStdString();
  EXPECT_TRUE(text.contains("d_max = ")) << text.toStdString();
  EXPECT_TRUE(text.contains(" mm")) << text.toStdString();
  EXPECT_TRUE(text.contains("harmonic balance")) << text.toStdString();
  // The pixel of a point maps back to it.
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(plot->pointAt(plot->pixelOf(i)), static_cast<long>(i));
}

TEST(SweepPanel, TwoDimensionalSweepFillsTheMap) {
  ParamSet p = shortSet();
  p.saturation.u_max = {5.0, 5.0};  // saturated early: both axes shape the path
  Panel t(p);
  t.panel->setAxis(0, "anti_windup.T2", 0.5e-3, 5e-3, 4, true);
  t.panel->setAxis(1, "saturation.u_max[0]", 3, 12, 3, false);
  t.panel->setMode("awca");
  t.panel->setMetric("area");
  const SweepRunPtr run = t.sweep();
  ASSERT_TRUE(run);
  EXPECT_EQ(run->result.points, 12u);
  EXPECT_EQ(run->result.rows.size() + run->result.skipped, 12u);
  SweepPlot* plot = t.panel->sweepPlot();
  EXPECT_EQ(plot->drawnPoints() + plot->hatchedPoints(), static_cast<int>(run->result.rows.size()));
  EXPECT_GT(plot->drawnPoints(), 0);
  // The colour scale names the metric and its unit.
  EXPECT_TRUE(plot->colorScaleLabel().contains("mm²")) << plot->colorScaleLabel().toStdString();
  for (size_t i = 0; i < 12; ++i) EXPECT_EQ(plot->pointAt(plot->pixelOf(i)), static_cast<long>(i));
  // Both axes vary the metrics: no flat direction.
  EXPECT_FALSE(plot->flatLabelVisible());
  // CSV export, written atomically: a header and one line per row.
  QTemporaryDir dir;
  const QString csv = dir.filePath("sweep.csv");
  QString err;
  ASSERT_TRUE(t.panel->exportCsv(csv, &err)) << err.toStdString();
  QFile f(csv);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  QList<QByteArray> lines;  // without the comment lines (the definition's hash, the set)
  for (const QByteArray& l : f.readAll().trimmed().split('\n'))
    if (!l.startsWith('#')) lines << l;
  EXPECT_EQ(lines.size(), static_cast<qsizetype>(run->result.rows.size() + 1));
  EXPECT_TRUE(lines[0].contains(",anti_windup.T2,saturation.u_max[0],")) << lines[0].toStdString();
  ASSERT_TRUE(t.panel->exportImage(dir.filePath("sweep.png"), &err)) << err.toStdString();
  ASSERT_TRUE(t.panel->exportImage(dir.filePath("sweep.pdf"), &err)) << err.toStdString();
  EXPECT_GT(QFile(dir.filePath("sweep.png")).size(), 1000);
  EXPECT_GT(QFile(dir.filePath("sweep.pdf")).size(), 1000);
}

TEST(SweepPanel, CancelStopsWithin100msAndKeepsThePointsDone) {
  // Many short runs: the sweep is surely still running when Cancel is clicked.
  Panel t(shortSet(1.0));
  t.panel->setAxis(0, "anti_windup.T2", 0.5e-3, 5e-3, 1000, true);
  t.panel->setSecondAxis(false);
  t.panel->setMode("awca");
  t.panel->setMetric("d_max");
  SweepRunPtr got;
  qint64 finishedAt = -1;
  QElapsedTimer clock;
  clock.start();
  QObject ctx;
  QObject::connect(t.panel->worker(), &SweepWorker::finished, &ctx, [&](SweepRunPtr r) {
    finishedAt = clock.nsecsElapsed();
    got = std::move(r);
  });
  unsigned long long progressed = 0;
  QObject::connect(t.panel->worker(), &SweepWorker::progress, &ctx,
                   [&](qulonglong done, qulonglong) { progressed = done; });
  // The event loop turns during the sweep: a 10 ms timer keeps firing.
  int ticks = 0;
  QTimer tick;
  QObject::connect(&tick, &QTimer::timeout, &ctx, [&] { ++ticks; });
  tick.start(10);
  QString err;
  ASSERT_TRUE(t.panel->startSweep(&err)) << err.toStdString();
  EXPECT_TRUE(t.panel->cancelButton()->isEnabled());
  // The event loop turns during the sweep: the timer fires, progress arrives.
  ASSERT_TRUE(test::waitFor([&] { return progressed >= 3 && ticks >= 2; }, 60000));
  const qint64 clickedAt = clock.nsecsElapsed();
  QTest::mouseClick(t.panel->cancelButton(), Qt::LeftButton);
  ASSERT_TRUE(test::waitFor([&] { return got != nullptr; }, 5000));
  const double ms = static_cast<double>(finishedAt - clickedAt) * 1e-6;
  EXPECT_LT(ms, 100.0) << "cancel took " << ms << " ms";
  EXPECT_TRUE(got->result.cancelled);
  EXPECT_GE(got->result.rows.size(), progressed);
  EXPECT_LT(got->result.rows.size(), 1000u);
  for (const auto& row : got->result.rows) EXPECT_GT(row.result.samples, 0);
  // The points done are drawn; the panel is ready for the next sweep.
  EXPECT_EQ(t.panel->sweepPlot()->run(), got);
  EXPECT_EQ(t.panel->sweepPlot()->drawnPoints() + t.panel->sweepPlot()->hatchedPoints(),
            static_cast<int>(got->result.rows.size()));
  EXPECT_TRUE(t.panel->runButton()->isEnabled());
  EXPECT_FALSE(t.panel->worker()->busy());
}

TEST(SweepPanel, ClickingAPointAppliesItAndOneUndoRestores) {
  Panel t;
  t.panel->setAxis(0, "anti_windup.T2", 0.5e-3, 5e-3, 4, true);
  t.panel->setAxis(1, "saturation.u_max[0]", 10, 40, 3, false);
  t.panel->setMode("awca");
  const SweepRunPtr run = t.sweep();
  ASSERT_TRUE(run);
  const ParamSet before = t.doc.params();
  SweepPlot* plot = t.panel->sweepPlot();
  const size_t index = 1 * 3 + 2;  // T2 = second value, u_max[0] = 40
  ASSERT_NE(plot->rowOf(index), nullptr);
  plot->plot()->replot();
  QTest::mouseClick(plot->plot(), Qt::LeftButton, {}, plot->pixelOf(index).toPoint());
  const std::vector<double> v = plot->valuesOf(index);
  EXPECT_EQ(getNumber(t.doc.params(), "anti_windup.T2"), v[0]);
  EXPECT_EQ(getNumber(t.doc.params(), "saturation.u_max[0]"), v[1]);
  EXPECT_EQ(t.doc.undoStack()->count(), 1);
  t.doc.undoStack()->undo();
  EXPECT_TRUE(sameParams(t.doc.params(), before));
  // Back on the swept set: its sweep is still the one on screen.
  EXPECT_EQ(t.panel->shown(), run);
}

TEST(SweepPanel, FlatDirectionIsSaidForT1AndNotForT2) {
  // The case: AWCA on `severe`, the whole scenario (the cycle time is reached). T2
  // changes the cycle time; T1 changes nothing of the path (eq. 14).
  const ParamSet p = applyPreset(ParamSet{}, "severe");
  const double T1 = p.anti_windup.T1, T2 = p.anti_windup.T2;
  Panel t(p);
  t.panel->setAxis(0, "anti_windup.T1", std::max(T1 / 2, T2 * 1.5), T1 * 4, 3, true);
  t.panel->setSecondAxis(false);
  t.panel->setMode("awca");
  const SweepRunPtr t1 = t.sweep();
  ASSERT_TRUE(t1);
  SweepPlot* plot = t.panel->sweepPlot();
  EXPECT_TRUE(plot->flatLabelVisible());
  // delta = u - v itself is what T1 scales (eq. 17): not a path metric.
  EXPECT_NE(t1->result.rows[0].result.metrics.delta_max,
            t1->result.rows[2].result.metrics.delta_max);
  // Not flat by luck: the metrics are not all zero.
  EXPECT_GT(t1->result.rows[0].result.metrics.d_max, 0);
  EXPECT_TRUE(plot->flatLabelText().contains("anti_windup.T1"))
      << plot->flatLabelText().toStdString();
  // The picker's tooltip says why.
  QComboBox* picker = t.panel->parameterPicker(0);
  const QString tip =
      picker->itemData(picker->findData("anti_windup.T1"), Qt::ToolTipRole).toString();
  EXPECT_TRUE(tip.contains("eq. (14)")) << tip.toStdString();
  EXPECT_TRUE(tip.contains("||H_delta||_1 = T1")) << tip.toStdString();

  t.panel->setAxis(0, "anti_windup.T2", T2 * 0.7, std::min(T2 * 1.5, T1 * 0.9), 3, true);
  const SweepRunPtr t2 = t.sweep();
  ASSERT_TRUE(t2);
  EXPECT_FALSE(plot->flatLabelVisible());
  EXPECT_EQ(t.panel->results().size(), 2u);
}

TEST(SweepPanel, FlatAxesComparesEveryMetric) {
  tune::SweepResult r;
  r.paths = {"a"};
  for (int i = 0; i < 3; ++i) {
    tune::SweepRow row;
    row.index = static_cast<size_t>(i);
    row.values = {static_cast<double>(i)};
    row.result.metrics.d_max = 1e-3;
    row.result.metrics.cycle_time = 0.9;
    r.rows.push_back(row);
  }
  EXPECT_EQ(flatAxes(r), std::vector<bool>{true});
  r.rows[2].result.metrics.t_sat = 1e-3;  // one metric of one point differs
  EXPECT_EQ(flatAxes(r), std::vector<bool>{false});
  r.rows[2].result.metrics.t_sat = 0;
  r.rows[2].result.metrics.delta_max = 10;  // |delta|_max is not a metric of the path
  EXPECT_EQ(flatAxes(r), std::vector<bool>{true});
  r.rows[1].result.metrics.d_max = 1e-3 * (1 + 1e-11);  // within the rounding of a run
  EXPECT_EQ(flatAxes(r), std::vector<bool>{true});
  r.rows[1].result.metrics.d_max = 1e-3 * (1 + 1e-6);
  EXPECT_EQ(flatAxes(r), std::vector<bool>{false});
  r.rows[1].result.metrics.d_max = 1e-3;
  EXPECT_EQ(flatAxes(r), std::vector<bool>{true});
  r.rows[1].result.metrics.diverged = true;
  EXPECT_EQ(flatAxes(r), std::vector<bool>{false});
}

TEST(SweepPanel, AbsoluteMetricsTableShowsUnits) {
  test::TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  MetricsTable* table = w->metricsTable();
  ASSERT_NE(table, nullptr);
  EXPECT_EQ(table->rowCount(), static_cast<int>(w->selectedModes().size()));
  EXPECT_EQ(table->columnTitle(0), "d_max [mm]");
  EXPECT_EQ(table->columnTitle(1), "Delta_A [mm²]");
  EXPECT_EQ(table->columnTitle(5), "cycle time [s]");
  // d_max in mm: the study's value times 1000.
  const auto study = w->currentStudy();
  const double dmax = study->runs[0].metrics.d_max * 1e3;
  EXPECT_NEAR(table->item(0, 0)->text().toDouble(), dmax, std::abs(dmax) * 1e-3 + 1e-9);
  ASSERT_NE(w->sweepPanel(), nullptr);
}

TEST(SweepPanel, TuneRunsTheTunerAndAppliesItsResultAsOneStep) {
  StudioDocument doc;
  doc.reset(ParamSet{});  // the paper's scenario: AWCA converges over T2's range
  const ParamSet before = doc.params();
  TuneDialog dlg(&doc, {"anti_windup.T2"}, "awca");
  bool done = false;
  QObject::connect(&dlg, &TuneDialog::tuneFinished, &dlg, [&] { done = true; });
  QString err;
  ASSERT_TRUE(dlg.start(&err)) << err.toStdString();
  EXPECT_TRUE(dlg.running());
  ASSERT_TRUE(test::waitFor([&] { return done; }, 120000));
  ASSERT_TRUE(dlg.result().has_value());
  const tune::TuneResult& r = *dlg.result();
  EXPECT_FALSE(r.cancelled);
  EXPECT_GT(r.runs, 0);
  ASSERT_EQ(r.optimum.x.size(), 1u);
  EXPECT_LE(r.optimum.objective, r.start.objective);
  // Side by side: the field, the objective, every metric with its unit.
  QTableWidget* table = dlg.comparison();
  ASSERT_EQ(table->rowCount(), 2 + static_cast<int>(metricNames().size()));
  EXPECT_EQ(table->verticalHeaderItem(0)->text(), "anti_windup.T2 [s]");
  EXPECT_EQ(table->verticalHeaderItem(2)->text(), "d_max [mm]");
  ASSERT_TRUE(r.optimum.feasible) << r.optimum.why;
  ASSERT_TRUE(dlg.applyResult());
  EXPECT_EQ(doc.params().anti_windup.T2, r.optimum.x[0]);
  EXPECT_EQ(doc.undoStack()->count(), 1);
  doc.undoStack()->undo();
  EXPECT_TRUE(sameParams(doc.params(), before));
  // Bad input is refused naming it.
  dlg.objectiveEdit()->setText("no_such_metric");
  EXPECT_FALSE(dlg.start(&err));
  EXPECT_TRUE(err.contains("no_such_metric")) << err.toStdString();
}

}  // namespace
}  // namespace fivebar::ui
