// Issue #17, items 1-3 and 5: numbers typed through the real editor (scientific notation, the
// locale's decimal separator and '.', refusals with a reason and the text kept), Enter hands the
// keys back to the window's shortcuts, the T2 < T1 bound explained in ms with a one-step fix,
// and sliders of bounds fine enough to hit a value.
#include <gtest/gtest.h>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QMouseEvent>
#include <QPushButton>
#include <QSlider>
#include <QTest>
#include <QUndoStack>

#include "tests/ui/ui_test_support.h"
#include "ui/model/realtime_runner.h"
#include "ui/plots/workspace_plot.h"
#include "ui/widgets/number_editor.h"
#include "ui/widgets/number_spin_box.h"
#include "ui/widgets/param_panel.h"

namespace fivebar::ui::test {
namespace {

/// Types `text` into the editor's spin box as a user would: focus, select all, keys, Enter.
void typeInto(NumberEditor* ed, const QString& text, bool enter = true) {
  QDoubleSpinBox* spin = ed->spinBox();
  spin->setFocus(Qt::MouseFocusReason);
  QTest::keyClick(spin, Qt::Key_A, Qt::ControlModifier);
  QTest::keyClick(spin, Qt::Key_Delete);
  QTest::keyClicks(spin, text);
  if (enter) QTest::keyClick(spin, Qt::Key_Return);
}

QString shownText(NumberEditor* ed) {
  return ed->spinBox()->findChild<QLineEdit*>()->text();
}

struct ActiveWindow : TestWindow {
  ActiveWindow() {
    window->activateWindow();
    QApplication::setActiveWindow(window.get());
    EXPECT_TRUE(QTest::qWaitForWindowActive(window.get()));
  }
};

TEST(NumberEntry, ParsesScientificLocaleAndDot) {
  const QLocale de(QLocale::German, QLocale::Germany), c = QLocale::c();
  EXPECT_DOUBLE_EQ(*NumberSpinBox::parse("7,5", de), 7.5);
  EXPECT_DOUBLE_EQ(*NumberSpinBox::parse("7.5", de), 7.5) << "'.' always";
  EXPECT_DOUBLE_EQ(*NumberSpinBox::parse("1e-3", de), 1e-3);
  EXPECT_DOUBLE_EQ(*NumberSpinBox::parse("2,5E+1", de), 25.0);
  EXPECT_DOUBLE_EQ(*NumberSpinBox::parse(" −2.5 ", c), -2.5);
  EXPECT_DOUBLE_EQ(*NumberSpinBox::parse(".5", c), 0.5);
  EXPECT_FALSE(NumberSpinBox::parse("7,5", c)) << "',' is no decimal separator in C";
  EXPECT_FALSE(NumberSpinBox::parse("abc", c));
  EXPECT_FALSE(NumberSpinBox::parse("1.2.3", c));
  EXPECT_FALSE(NumberSpinBox::parse("1e", c));
  EXPECT_FALSE(NumberSpinBox::parse("inf", c));
  EXPECT_FALSE(NumberSpinBox::parse("1e999", c));
  EXPECT_FALSE(NumberSpinBox::parse("", c));
}

TEST(NumberEntry, TypedStringsThroughTheEditorInAGermanLocale) {
  const QLocale saved;
  QLocale::setDefault(QLocale(QLocale::German, QLocale::Germany));
  {
    TestWindow w;
    ASSERT_TRUE(w.waitCurrent());
    ParamPanel* panel = w->paramPanel();
    NumberEditor* tt = panel->numberEditor("anti_windup.T_t");  // shown in ms
    ASSERT_NE(tt, nullptr);
    ASSERT_EQ(tt->spinBox()->locale().decimalPoint(), QStringLiteral(","));

    typeInto(tt, "7,5");
    EXPECT_FALSE(tt->hasError()) << tt->errorText().toStdString();
    EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T_t, 7.5e-3) << "7,5 ms, not 75";

    typeInto(tt, "12.25");
    EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T_t, 12.25e-3) << "'.' always";

    // Scientific notation, in the unit shown: 1e1 ms = 10 ms.
    typeInto(tt, "1e1");
    EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T_t, 10e-3) << "not 11";
    NumberEditor* d = panel->numberEditor("controller.D");
    typeInto(d, "5e-1");
    EXPECT_DOUBLE_EQ(w->document()->params().controller.D, 0.5);

    // Not a number: refused with the field named, the text kept, nothing applied.
    const ParamSet before = w->document()->params();
    const int steps = w->document()->undoStack()->count();
    typeInto(tt, "abc");
    EXPECT_TRUE(tt->hasError());
    EXPECT_TRUE(tt->property("invalid").toBool()) << "the red frame";
    EXPECT_TRUE(tt->errorText().contains("T_t")) << tt->errorText().toStdString();
    EXPECT_TRUE(tt->errorText().contains("abc")) << tt->errorText().toStdString();
    EXPECT_EQ(shownText(tt), QStringLiteral("abc")) << "the letters stay where they were typed";
    EXPECT_FALSE(tt->findChild<QLabel*>("error_anti_windup.T_t")->isHidden());
    EXPECT_TRUE(sameParams(w->document()->params(), before));
    EXPECT_EQ(w->document()->undoStack()->count(), steps);
    EXPECT_EQ(tt->spinBox()->hasFocus(), true) << "a refused entry keeps the focus";

    // Outside the domain: refused naming the bound and the value, not clamped.
    typeInto(d, "-3");
    EXPECT_TRUE(d->hasError());
    EXPECT_TRUE(d->errorText().contains("below the bound")) << d->errorText().toStdString();
    EXPECT_TRUE(d->errorText().contains("-3")) << d->errorText().toStdString();
    EXPECT_EQ(shownText(d), QStringLiteral("-3"));
    EXPECT_DOUBLE_EQ(w->document()->params().controller.D, 0.5);

    // Focus moving away keeps the refused text and its reason.
    typeInto(tt, "12x", false);
    panel->numberEditor("controller.Ts")->spinBox()->setFocus();
    EXPECT_EQ(shownText(tt), QStringLiteral("12x"));
    EXPECT_TRUE(tt->hasError());

    // A valid entry clears the mark.
    typeInto(tt, "9");
    EXPECT_FALSE(tt->hasError());
    EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T_t, 9e-3);
  }
  QLocale::setDefault(saved);
}

TEST(Focus, EnterHandsTheKeysBackToTheWindowShortcuts) {
  ActiveWindow w;
  ASSERT_TRUE(w.waitCurrent());
  NumberEditor* d = w->paramPanel()->numberEditor("controller.D");
  typeInto(d, "0.8");
  EXPECT_DOUBLE_EQ(w->document()->params().controller.D, 0.8);
  EXPECT_FALSE(d->spinBox()->hasFocus()) << "Enter hands the focus back";
  EXPECT_EQ(QApplication::focusWidget(), static_cast<QWidget*>(w->workspacePlot()));

  // Space plays (real time), '.' steps, Home resets: each reaches the window.
  QWidget* target = QApplication::focusWidget();
  ASSERT_NE(target, nullptr);
  QTest::keyClick(target, Qt::Key_Space);
  EXPECT_EQ(w->runMode(), MainWindow::RunMode::Realtime);
  EXPECT_TRUE(w->runner()->playing()) << "Space plays";
  QTest::keyClick(target, Qt::Key_Space);
  EXPECT_FALSE(w->runner()->playing()) << "Space pauses";
  const double t0 = w->runner()->simTime();
  QTest::keyClick(target, Qt::Key_Period);
  EXPECT_GT(w->runner()->simTime(), t0) << "'.' steps";
  QTest::keyClick(target, Qt::Key_Home);
  EXPECT_EQ(w->runner()->simTime(), 0.0) << "Home resets";
  EXPECT_DOUBLE_EQ(w->document()->params().controller.D, 0.8) << "no field was touched";

  // Focus on a slider, a choice or a check box (no text field): the shortcuts still work.
  for (QWidget* wdg : {static_cast<QWidget*>(d->slider()),
                       static_cast<QWidget*>(w->paramPanel()->choiceEditor("plant.type")),
                       static_cast<QWidget*>(w->paramPanel()->flagEditor("saturation.mode"))}) {
    ASSERT_NE(wdg, nullptr);
    wdg->setFocus();
    const double t1 = w->runner()->simTime();
    QTest::keyClick(wdg, Qt::Key_Period);
    EXPECT_GT(w->runner()->simTime(), t1) << wdg->objectName().toStdString();
    QTest::keyClick(wdg, Qt::Key_Home);
    EXPECT_EQ(w->runner()->simTime(), 0.0) << wdg->objectName().toStdString();
    const bool playing = w->runner()->playing();
    QTest::keyClick(wdg, Qt::Key_Space);
    EXPECT_NE(w->runner()->playing(), playing) << wdg->objectName().toStdString();
    if (w->runner()->playing()) w->runner()->pause();
  }
  EXPECT_FALSE(w->paramPanel()->flagEditor("saturation.mode")->isChecked())
      << "Space played instead of toggling the box";

  // While a text field is being edited, the keys are its own.
  d->spinBox()->setFocus();
  QTest::keyClick(d->spinBox(), Qt::Key_A, Qt::ControlModifier);
  QTest::keyClicks(d->spinBox(), "1.");
  EXPECT_EQ(shownText(d), QStringLiteral("1.")) << "'.' is the decimal point here";
  EXPECT_EQ(w->runner()->simTime(), 0.0) << "'.' did not step";
  // Escape restores the value and hands the keys back.
  QTest::keyClick(d->spinBox(), Qt::Key_Escape);
  EXPECT_FALSE(d->spinBox()->hasFocus());
  EXPECT_DOUBLE_EQ(w->document()->params().controller.D, 0.8);
}

TEST(CrossBound, T2AboveT1IsExplainedInMsKeptAndFixedInOneStep) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  ParamPanel* panel = w->paramPanel();
  NumberEditor* t1 = panel->numberEditor("anti_windup.T1");
  NumberEditor* t2 = panel->numberEditor("anti_windup.T2");
  const ParamSet before = w->document()->params();  // T1 = 7 ms, T2 = 1.75 ms
  const int steps = w->document()->undoStack()->count();

  typeInto(t2, "30");
  EXPECT_TRUE(t2->hasError());
  EXPECT_TRUE(t2->errorText().contains("30 ms")) << t2->errorText().toStdString();
  EXPECT_TRUE(t2->errorText().contains("T_1 = 7 ms")) << t2->errorText().toStdString();
  EXPECT_FALSE(t2->errorText().contains(" s ")) << "no seconds in an editor in ms";
  EXPECT_TRUE(t1->hasError()) << "T1 is framed too";
  EXPECT_TRUE(t1->property("invalid").toBool());
  EXPECT_EQ(shownText(t2), QStringLiteral("30.000")) << "the typed T2 stays";
  EXPECT_TRUE(sameParams(w->document()->params(), before));
  ASSERT_TRUE(panel->pendingKey());
  EXPECT_EQ(*panel->pendingKey(), QStringLiteral("anti_windup.T2"));

  // The offer: raise T1 keeping the ratio T1/T2 = 4 -> 120 ms; both in one undo step.
  QPushButton* fix = t2->fixButton();
  ASSERT_FALSE(fix->isHidden());
  EXPECT_EQ(fix->text(), QStringLiteral("Raise T_1 to 120 ms"));
  QTest::mouseClick(fix, Qt::LeftButton);
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T1, 0.12);
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T2, 0.03);
  EXPECT_EQ(w->document()->undoStack()->count(), steps + 1) << "one undo step";
  EXPECT_FALSE(t1->hasError());
  EXPECT_FALSE(t2->hasError());
  EXPECT_FALSE(panel->pendingKey());
  w->document()->undoStack()->undo();
  EXPECT_TRUE(sameParams(w->document()->params(), before)) << "one undo restores both";

  // A typed T2 is kept while T1 is raised by hand, and applied once it fits.
  typeInto(t2, "30");
  ASSERT_TRUE(panel->pendingKey());
  typeInto(t1, "20");  // raised, not enough: T2 still waits
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T1, 0.02);
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T2, before.anti_windup.T2);
  EXPECT_TRUE(panel->pendingKey());
  EXPECT_EQ(shownText(t2), QStringLiteral("30.000"));
  typeInto(t1, "40");
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T1, 0.04);
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T2, 0.03) << "applied with T1";
  EXPECT_FALSE(panel->pendingKey());
  EXPECT_FALSE(t2->hasError());

  // Lowering T1 below T2 offers to lower T2.
  typeInto(t1, "10");
  EXPECT_TRUE(t1->hasError());
  EXPECT_TRUE(t1->fixButton()->text().startsWith("Lower T_2 to"))
      << t1->fixButton()->text().toStdString();
  QTest::mouseClick(t1->fixButton(), Qt::LeftButton);
  EXPECT_DOUBLE_EQ(w->document()->params().anti_windup.T1, 0.01);
  EXPECT_LT(w->document()->params().anti_windup.T2, 0.01);
}

void shiftMove(QSlider* s, int x) {
  QMouseEvent e(QEvent::MouseMove, QPointF(x, s->height() / 2), s->mapToGlobal(QPointF(x, 0)),
                Qt::NoButton, Qt::LeftButton, Qt::ShiftModifier);
  QApplication::sendEvent(s, &e);
}

TEST(Sliders, BoundsAndLimitsHaveALogAndAFineScale) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  for (const char* key : {"saturation.u_max[0]", "robot.tau_max"}) {
    NumberEditor* ed = w->paramPanel()->numberEditor(key);
    ASSERT_NE(ed, nullptr);
    QSlider* s = ed->slider();
    EXPECT_NE(s->toolTip().indexOf("logarithmic"), -1) << key;
    typeInto(ed, "2");  // a linear slider would move 5 % of this per step
    const double v0 = ed->value();
    ASSERT_DOUBLE_EQ(v0, 2.0);
    // Logarithmic: one slider step is the same fraction of the value at 2 and at 25 m/s².
    s->setValue(s->value() + 1);
    const double v1 = ed->value();
    EXPECT_GT(v1, v0) << key;
    EXPECT_LT((v1 - v0) / v0, 0.006) << key << ": " << v0 << " -> " << v1 << " for one step";
    // Shift+drag: one pixel of the mouse moves the value by a tenth of a coarse pixel.
    const int perPx = NumberEditor::kSliderSteps / std::max(1, s->width());
    ASSERT_GT(perPx, 0);
    s->setSliderDown(true);
    const int x0 = s->width() / 2;
    shiftMove(s, x0);
    const double a = ed->value();
    shiftMove(s, x0 + 1);
    shiftMove(s, x0 + 2);
    const double b = ed->value();
    s->setSliderDown(false);
    EXPECT_GT(b, a) << key;
    EXPECT_LT((b - a) / a / 2, 0.006)
        << key << ": " << a << " -> " << b << " for 2 px (" << s->width() << " px groove)";
  }
}

}  // namespace
}  // namespace fivebar::ui::test
