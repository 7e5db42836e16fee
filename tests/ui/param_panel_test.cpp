// The parameters panel drives the document, the document drives the runs, the runs reach the
// plots; undo restores; an invalid combination is marked and not applied.
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QSlider>
#include <QUndoStack>

#include "tests/ui/ui_test_support.h"
#include "ui/plots/plot_panel.h"
#include "ui/widgets/number_editor.h"
#include "ui/widgets/param_panel.h"

namespace fivebar::ui::test {
namespace {

QCPGraph* graphNamed(PlotPanel* p, const QString& name) {
  for (int i = 0; i < p->plot()->graphCount(); ++i)
    if (p->plot()->graph(i)->name() == name) return p->plot()->graph(i);
  return nullptr;
}

double maxValue(const QCPGraph* g) {
  double m = -1e300;
  for (auto it = g->data()->constBegin(); it != g->data()->constEnd(); ++it)
    m = std::max(m, it->value);
  return m;
}

TEST(ParamPanel, SliderChangesParamsResimulatesAndReachesThePlots) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  PlotPanel* dist = w->plot("distortion");
  ASSERT_NE(dist, nullptr);
  QCPGraph* before = graphNamed(dist, "AWCA");
  ASSERT_NE(before, nullptr);
  ASSERT_GT(before->data()->size(), 100);
  const double dBefore = maxValue(before);
  const double D0 = w->document()->params().controller.D;
  const auto gen0 = w->worker()->latest();

  NumberEditor* ed = w->paramPanel()->numberEditor("controller.D");
  ASSERT_NE(ed, nullptr);
  ed->slider()->setValue(ed->slider()->value() + 250);  // as a click on the groove would
  const double D1 = w->document()->params().controller.D;
  EXPECT_NE(D1, D0);
  EXPECT_NEAR(D1, ed->spinBox()->value(), 1e-12);
  EXPECT_GT(w->worker()->latest(), gen0) << "the change must start a new run";

  ASSERT_TRUE(w.waitCurrent());
  EXPECT_EQ(w->currentStudy()->params.controller.D, D1);
  QCPGraph* after = graphNamed(dist, "AWCA");
  ASSERT_NE(after, nullptr);
  EXPECT_GT(after->data()->size(), 100);
  EXPECT_NE(maxValue(after), dBefore) << "the plot must hold the new run's data";
  // Every plot got the new data.
  for (PlotPanel* p : w->plots())
    EXPECT_GT(p->plot()->plottableCount(), 0) << p->id().toStdString();
}

TEST(ParamPanel, UndoRestoresAndOneDragIsOneStep) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QUndoStack* stack = w->document()->undoStack();
  NumberEditor* ed = w->paramPanel()->numberEditor("anti_windup.T1");
  ASSERT_NE(ed, nullptr);
  const double T1 = w->document()->params().anti_windup.T1;
  const int steps = stack->count();

  // A drag: pressed, several moves, released.
  ed->slider()->setSliderDown(true);
  for (int k = 1; k <= 6; ++k) ed->slider()->setValue(ed->slider()->value() + 15);
  ed->slider()->setSliderDown(false);
  const double T1drag = w->document()->params().anti_windup.T1;
  EXPECT_NE(T1drag, T1);
  EXPECT_EQ(stack->count(), steps + 1) << "one drag, one undo step";

  // A typed value is another step.
  ed->spinBox()->setValue(9.5);
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T1, 9.5e-3);
  EXPECT_EQ(stack->count(), steps + 2);

  stack->undo();
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T1, T1drag);
  EXPECT_NEAR(ed->spinBox()->value(), T1drag * 1e3, 1e-9) << "the editor follows the document";
  stack->undo();
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T1, T1);
  stack->redo();
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T1, T1drag);
  ASSERT_TRUE(w.waitCurrent());
  EXPECT_DOUBLE_EQ(w->currentStudy()->params.anti_windup.T1, T1drag) << "undo and redo re-simulate";
}

TEST(ParamPanel, InvalidCombinationIsMarkedAndNotApplied) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  ParamPanel* panel = w->paramPanel();
  const ParamSet before = w->document()->params();
  ASSERT_LT(before.anti_windup.T2, before.anti_windup.T1);
  const int steps = w->document()->undoStack()->count();
  const auto gen = w->worker()->latest();

  NumberEditor* t2 = panel->numberEditor("anti_windup.T2");
  ASSERT_NE(t2, nullptr);
  t2->spinBox()->setValue(before.anti_windup.T1 * 1e3 + 1.0);  // T2 = T1 + 1 ms

  EXPECT_TRUE(panel->hasError("anti_windup.T2"));
  EXPECT_TRUE(t2->property("invalid").toBool()) << "the red frame";
  EXPECT_TRUE(panel->errorText("anti_windup.T2").contains("T_1"))
      << panel->errorText("anti_windup.T2").toStdString();
  auto* label = t2->findChild<QLabel*>("error_anti_windup.T2");
  ASSERT_NE(label, nullptr);
  EXPECT_FALSE(label->isHidden()) << "the reason next to it";
  EXPECT_TRUE(sameParams(w->document()->params(), before)) << "not applied";
  EXPECT_EQ(w->document()->undoStack()->count(), steps);
  EXPECT_EQ(w->worker()->latest(), gen) << "no run for a refused value";

  // Lowering T1 below T2 is refused the same way; the conflicting field is framed too.
  NumberEditor* t1 = panel->numberEditor("anti_windup.T1");
  t1->spinBox()->setValue(before.anti_windup.T2 * 1e3 * 0.5);
  EXPECT_TRUE(panel->hasError("anti_windup.T1"));
  EXPECT_TRUE(sameParams(w->document()->params(), before));

  // A valid value clears the marks and applies.
  t2->spinBox()->setValue(2.0);
  EXPECT_FALSE(panel->hasError("anti_windup.T2"));
  EXPECT_FALSE(panel->hasError("anti_windup.T1"));
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T2, 2.0e-3);
}

TEST(ParamPanel, LinkedSaturationBoundsMoveTogether) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  ParamPanel* panel = w->paramPanel();
  panel->setLinkedUmax(true);
  panel->numberEditor("saturation.u_max[0]")->spinBox()->setValue(30.0);
  EXPECT_DOUBLE_EQ(w->document()->params().saturation.u_max[0], 30.0);
  EXPECT_DOUBLE_EQ(w->document()->params().saturation.u_max[1], 30.0);
  panel->setLinkedUmax(false);
  panel->numberEditor("saturation.u_max[1]")->spinBox()->setValue(20.0);
  EXPECT_DOUBLE_EQ(w->document()->params().saturation.u_max[0], 30.0);
  EXPECT_DOUBLE_EQ(w->document()->params().saturation.u_max[1], 20.0);
}

TEST(ParamPanel, ChoicesAndFlagsEditTheDocument) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  ParamPanel* panel = w->paramPanel();
  QCheckBox* torque = panel->flagEditor("saturation.mode");
  ASSERT_NE(torque, nullptr);
  torque->click();
  EXPECT_EQ(w->document()->params().saturation.mode, SaturationMode::Torque);
  QComboBox* scen = panel->choiceEditor("scenario.builtin");
  ASSERT_NE(scen, nullptr);
  const int severe = scen->findData("severe");
  ASSERT_GE(severe, 0);
  scen->setCurrentIndex(severe);
  emit scen->activated(severe);
  EXPECT_EQ(w->document()->params().scenario.builtin, ScenarioKind::Severe);
  // "custom" without segments is refused where it is.
  const int custom = scen->findData("custom");
  scen->setCurrentIndex(custom);
  emit scen->activated(custom);
  EXPECT_TRUE(panel->hasError("scenario.builtin"));
  EXPECT_EQ(w->document()->params().scenario.builtin, ScenarioKind::Severe);
  w->document()->undoStack()->undo();
  EXPECT_EQ(w->document()->params().scenario.builtin, ScenarioKind::Paper);
  EXPECT_FALSE(panel->hasError("scenario.builtin"))
      << "the document's values replace a refused edit";
}

}  // namespace
}  // namespace fivebar::ui::test
