// Issue #15, the studio: the governor switch (one undo step, the governor's group follows it),
// sdot(t) under the positions and the reference drawn as governed (the trace's x_ref, y_ref).
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <QAction>
#include <QComboBox>
#include <QUndoStack>
#include <algorithm>
#include <cmath>

#include "tests/ui/ui_test_support.h"
#include "ui/model/param_fields.h"
#include "ui/plots/position_plot.h"
#include "ui/widgets/number_editor.h"
#include "ui/widgets/param_panel.h"

namespace fivebar::ui::test {
namespace {

QAction* governorSwitch(MainWindow& w) {
  return w.findChild<QAction*>("governor_action");
}

std::vector<QCPGraph*> graphsIn(PositionPlot* p, int rect) {
  std::vector<QCPGraph*> out;
  QCPAxis* value = p->axisRectAt(rect)->axis(QCPAxis::atLeft);
  for (int i = 0; i < p->plot()->graphCount(); ++i)
    if (p->plot()->graph(i)->valueAxis() == value) out.push_back(p->plot()->graph(i));
  return out;
}

QCPGraph* graphNamed(PlotPanel* p, const QString& name, int rectIndex) {
  auto* pp = qobject_cast<PositionPlot*>(p);
  for (QCPGraph* g : graphsIn(pp, rectIndex))
    if (g->name() == name) return g;
  return nullptr;
}

/// The index of the trace's row at time t exactly (tr.size() when there is none): the rows'
/// times increase.
size_t rowAt(const Trace& tr, double t) {
  const auto it = std::lower_bound(tr.rows.begin(), tr.rows.end(), t,
                                   [](const auto& row, double v) { return row[kT] < v; });
  return it != tr.rows.end() && (*it)[kT] == t ? static_cast<size_t>(it - tr.rows.begin())
                                               : tr.size();
}

ParamSet severeAt2x(const ParamSet& base, bool governor) {
  ParamSet p = base;
  p.scenario.builtin = ScenarioKind::Severe;
  p.scenario.speed_factor = 2.0;
  p.governor.enabled = governor;
  return p;
}

TEST(Governor, TheSwitchTogglesGovernorEnabledAsOneUndoStep) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QAction* sw = governorSwitch(*w);
  ASSERT_NE(sw, nullptr);
  EXPECT_TRUE(sw->isCheckable());
  EXPECT_FALSE(sw->isChecked());
  EXPECT_FALSE(sw->toolTip().isEmpty());
  QUndoStack* stack = w->document()->undoStack();
  const int steps = stack->count();
  // The governor's fields are greyed while it is off.
  auto* method = w->paramPanel()->findChild<QComboBox*>("combo_governor.method");
  ASSERT_NE(method, nullptr);
  EXPECT_FALSE(method->isEnabled());
  const auto gen0 = w->worker()->latest();

  sw->trigger();
  EXPECT_TRUE(w->document()->params().governor.enabled);
  EXPECT_TRUE(sw->isChecked());
  EXPECT_EQ(stack->count(), steps + 1) << "one undo step";
  EXPECT_GT(w->worker()->latest(), gen0) << "the switch re-runs the study";
  EXPECT_TRUE(method->isEnabled());
  // lookahead (the default): its reserve is enabled, online's gains are not.
  EXPECT_TRUE(w->paramPanel()->numberEditor("governor.reserve")->isEnabled());
  EXPECT_FALSE(w->paramPanel()->numberEditor("governor.gain_sat")->isEnabled());
  ASSERT_TRUE(w.waitCurrent());
  EXPECT_TRUE(w->currentStudy()->params.governor.enabled);

  stack->undo();
  EXPECT_FALSE(w->document()->params().governor.enabled);
  EXPECT_FALSE(sw->isChecked()) << "an undo sets the switch back";
  EXPECT_FALSE(method->isEnabled());
  stack->redo();
  EXPECT_TRUE(w->document()->params().governor.enabled);
  EXPECT_TRUE(sw->isChecked());
  sw->trigger();
  EXPECT_FALSE(w->document()->params().governor.enabled);
  EXPECT_EQ(stack->count(), steps + 2);
  ASSERT_TRUE(w.waitCurrent());
}

TEST(Governor, PositionsShowSdotAndTheGovernedReference) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  auto* pos = qobject_cast<PositionPlot*>(w->plot("positions"));
  ASSERT_NE(pos, nullptr);
  EXPECT_FALSE(pos->sdotShown()) << "without the governor the plot is the paper's";
  EXPECT_EQ(pos->plot()->axisRects().size(), 2);

  w->document()->change(severeAt2x(w->document()->params(), true), "severe 2x, governed");
  ASSERT_TRUE(w.waitCurrent(60000));
  const auto study = w->currentStudy();
  ASSERT_TRUE(pos->sdotShown());
  ASSERT_TRUE(pos->governedReference());
  EXPECT_EQ(pos->plot()->axisRects().size(), 3);
  // sdot of every lane, below 1 somewhere (severe at 2x overloads both parts).
  int lanes = 0;
  for (QCPGraph* g : graphsIn(pos, PositionPlot::kSdotRect)) {
    if (g->property("nocursor").toBool()) continue;  // the dashed line at 1
    ++lanes;
    double lo = 2;
    for (auto it = g->data()->constBegin(); it != g->data()->constEnd(); ++it)
      if (std::isfinite(it->value)) lo = std::min(lo, it->value);
    EXPECT_LT(lo, 0.9) << g->name().toStdString();
    EXPECT_GT(lo, 0.0);
  }
  EXPECT_EQ(lanes, static_cast<int>(study->runs.size()));
  QCPAxis* sAxis = pos->axisRectAt(PositionPlot::kSdotRect)->axis(QCPAxis::atLeft);
  EXPECT_DOUBLE_EQ(sAxis->range().lower, 0.0);
  EXPECT_DOUBLE_EQ(sAxis->range().upper, 1.05);

  // The reference drawn is the focus lane's x_ref / y_ref column, not the nominal timing.
  const int focus = runIndex(*study, name(study->params.anti_windup.mode));
  ASSERT_GE(focus, 0);
  const Trace& tr = *study->runs[static_cast<size_t>(focus)].trace;
  for (int rect = 0; rect < 2; ++rect) {
    QCPGraph* ref = graphNamed(pos, "reference (governed)", rect);
    ASSERT_NE(ref, nullptr);
    // The plots hold the runs decimated to the pixel grid of the time axis in view
    // (ui/plots/pixel_decimation): every point drawn is a row of the trace, the first among them.
    ASSERT_GE(static_cast<size_t>(ref->data()->size()), 2u);
    ASSERT_LE(static_cast<size_t>(ref->data()->size()), tr.size());
    const int col = rect == 0 ? kXref : kYref;
    EXPECT_EQ(ref->data()->constBegin()->key, tr.rows.front()[kT]);
    double lag = 0;  // the largest distance to the nominal reference at the same time
    for (auto it = ref->data()->constBegin(); it != ref->data()->constEnd(); ++it) {
      const size_t i = rowAt(tr, it->key);
      ASSERT_LT(i, tr.size()) << "a point drawn at t = " << it->key << " is no row of the trace";
      ASSERT_EQ(it->value, tr.rows[i][col]);
      const Vec2 nominal = study->trajectory->eval(tr.rows[i][kT]).x;
      lag = std::max(lag, std::abs(it->value - (rect == 0 ? nominal.x() : nominal.y())));
    }
    EXPECT_GT(lag, 0.01) << "the governed reference lags the nominal one (rect " << rect << ")";
  }

  // Off again: the sdot rect goes, the reference is the nominal one.
  w->document()->change(severeAt2x(w->document()->params(), false), "severe 2x");
  ASSERT_TRUE(w.waitCurrent(60000));
  EXPECT_FALSE(pos->sdotShown());
  EXPECT_FALSE(pos->governedReference());
  EXPECT_EQ(pos->plot()->axisRects().size(), 2);
  EXPECT_TRUE(graphsIn(pos, PositionPlot::kSdotRect).empty());
  EXPECT_EQ(graphNamed(pos, "reference (governed)", 0), nullptr);
  EXPECT_NE(graphNamed(pos, "reference", 0), nullptr);
}

TEST(Governor, OnlineDrawsEveryLanesOwnGovernedReference) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  ParamSet p = severeAt2x(w->document()->params(), true);
  p.governor.method = GovernorMethod::Online;
  w->document()->change(p, "severe 2x, online");
  ASSERT_TRUE(w.waitCurrent(60000));
  auto* pos = qobject_cast<PositionPlot*>(w->plot("positions"));
  const auto study = w->currentStudy();
  const int focus = runIndex(*study, name(study->params.anti_windup.mode));
  int others = 0;
  for (size_t l = 0; l < study->runs.size(); ++l) {
    if (static_cast<int>(l) == focus) continue;
    const QString label = pos->scene().lanes[l].label;
    // "AWCS reference", or with the legend's divergence reason: "saturated (diverged: …)
    // reference".
    QCPGraph* g = nullptr;
    for (QCPGraph* c : graphsIn(pos, 0))
      if (c->name().startsWith(label) && c->name().endsWith(" reference")) g = c;
    ASSERT_NE(g, nullptr) << label.toStdString();
    const Trace& tr = *study->runs[l].trace;
    // Decimated to the pixel grid of the view: every point drawn is a row of the lane's trace,
    // its own governed x_ref.
    ASSERT_GE(static_cast<size_t>(g->data()->size()), 2u);
    ASSERT_LE(static_cast<size_t>(g->data()->size()), tr.size());
    for (auto it = g->data()->constBegin(); it != g->data()->constEnd(); ++it) {
      const size_t i = rowAt(tr, it->key);
      ASSERT_LT(i, tr.size()) << label.toStdString() << ": t = " << it->key;
      ASSERT_EQ(it->value, tr.rows[i][kXref]) << label.toStdString();
    }
    ++others;
  }
  EXPECT_GE(others, 1);
}

TEST(Governor, TelemetryWithoutSdotDrawsNothingAndDoesNotShowTheAxis) {
  // A lane whose rows carry sdot NaN (a controller's telemetry) and a set without the governor:
  // no sdot axis; with a lane at sdot 0.5 the axis shows, and the NaN lane's curve is all gaps.
  Trace nan, slow;
  for (int i = 0; i < 50; ++i) {
    Trace::Row r{};
    r[kT] = i * 1e-3;
    r[kSdot] = std::nan("");
    nan.rows.push_back(r);
    r[kSdot] = 0.5;
    slow.rows.push_back(r);
  }
  PlotScene scene;
  PlotLane lane;
  lane.label = "controller";
  lane.trace = &nan;
  lane.finished = true;
  scene.lanes.push_back(lane);
  EXPECT_FALSE(sceneIsGoverned(scene));
  PositionPlot plot;
  plot.setScene(scene);
  EXPECT_FALSE(plot.sdotShown());
  lane.label = "other run";
  lane.trace = &slow;
  scene.lanes.push_back(lane);
  EXPECT_TRUE(sceneIsGoverned(scene));
  plot.setScene(scene);
  plot.appendRows(0, 0, nan.size());
  plot.appendRows(1, 0, slow.size());
  plot.fitAll();
  ASSERT_TRUE(plot.sdotShown());
  std::vector<QCPGraph*> lanes;
  for (QCPGraph* g : graphsIn(&plot, PositionPlot::kSdotRect))
    if (!g->property("nocursor").toBool()) lanes.push_back(g);
  ASSERT_EQ(lanes.size(), 2u);
  for (auto it = lanes[0]->data()->constBegin(); it != lanes[0]->data()->constEnd(); ++it)
    EXPECT_TRUE(std::isnan(it->value));
  EXPECT_EQ(lanes[1]->data()->constBegin()->value, 0.5);
  QCPAxis* sAxis = plot.axisRectAt(PositionPlot::kSdotRect)->axis(QCPAxis::atLeft);
  EXPECT_DOUBLE_EQ(sAxis->range().upper, 1.05);
}

TEST(Governor, TheGovernorGroupHoldsTheGovernorFields) {
  EXPECT_TRUE(paramGroups().contains(kGovernorGroup));
  for (const char* key :
       {"governor.enabled", "governor.method", "governor.reserve", "governor.sddot_max",
        "governor.sdot_min", "governor.gain_sat", "governor.gain_err", "governor.error_free"}) {
    const ParamField* f = findField(key);
    ASSERT_NE(f, nullptr) << key;
    EXPECT_EQ(f->group, kGovernorGroup) << key;
  }
  EXPECT_EQ(fieldForError("governor.sdot_min"), "governor.sdot_min");
  EXPECT_EQ(friendlyError("governor.sdot_min: expected >= 0.01"), "ṡ_min: expected >= 0.01");
}

}  // namespace
}  // namespace fivebar::ui::test
