// The teaching parts of the studio (issue #16): the lesson pane applies each step's parameters,
// plots and views, Next/Back (and Page Down/Up) walk the steps, leaving restores the user's set,
// file name and history, an exercise hides the result until it is answered; every plot's "?"
// explains it with its equation; the presentation mode hides the panels, scales the plots, keeps
// a step's views, carries an exercise's answer controls on its cover, and Escape restores.
#include <gtest/gtest.h>
#include <qcustomplot.h>
#include <QApplication>
#include <QDockWidget>
#include <QFile>
#include <QGroupBox>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPushButton>
#include <QRadioButton>
#include <QTemporaryDir>
#include <QTest>
#include <QTextBrowser>
#include <QToolButton>

#include "core/lesson/lesson.hpp"
#include "tests/ui/ui_test_support.h"
#include "ui/lesson/exercise_cover.h"
#include "ui/lesson/lesson_pane.h"
#include "ui/lesson/lesson_session.h"
#include "ui/lesson/presentation.h"
#include "ui/lesson/theory.h"
#include "ui/plots/plot_panel.h"
#include "ui/plots/sweep_plot.h"
#include "ui/plots/workspace_plot.h"
#include "ui/widgets/sweep_panel.h"

namespace fivebar::ui::test {
namespace {

// A lesson written here (not read from resources/lessons/), so that these tests check the
// studio, whatever the built-in lessons say.
lesson::Lesson testLesson() {
  lesson::Lesson l;
  l.id = "test";
  l.title = "A test lesson";
  l.params = nlohmann::json::object({{"scenario.speed_factor", 1.0}});
  lesson::Step a;
  a.title = "Damping";
  a.text = "<p>D changes the cascade (eq. 12).</p>";
  a.params = nlohmann::json::object({{"controller.D", 1.2}});
  a.modes = {"linear", "saturated"};
  a.plots = {"distortion", "actuation"};
  lesson::PlotView v;
  v.plot = "distortion";
  v.x_range = std::make_pair(0.25, 0.75);
  v.y_range = std::make_pair(-0.5, 4.0);
  a.views = {v};
  lesson::Annotation arrow;
  arrow.plot = "distortion";
  arrow.kind = "arrow";
  arrow.x0 = 0.3, arrow.y0 = 3, arrow.x1 = 0.5, arrow.y1 = 1;
  arrow.text = "the bump";
  lesson::Annotation band;
  band.plot = "distortion";
  band.kind = "band";
  band.y0 = 0, band.y1 = 1;
  band.text = "1 mm";
  a.annotations = {arrow, band};
  a.checks = {{"linear settles"}};
  lesson::Step b;
  b.title = "T2";
  b.text = "<p>T2 of eq. (14).</p>";
  b.params = nlohmann::json::object({{"anti_windup.T2", 0.003}});
  b.plots = {"workspace", "comparison"};
  lesson::PlotView w;
  w.plot = "comparison";
  w.y_range = std::make_pair(0.0, 2.0);
  b.views = {w};
  lesson::Step c;
  c.title = "Predict";
  c.text = "<p>Which mode keeps the path?</p>";
  c.params = nlohmann::json::object({{"controller.D", 0.9}});
  c.plots = {"velocity_locus"};
  lesson::Exercise e;
  e.question = "Which one?";
  e.kind = "choice";
  e.choices = {"saturated", "AWCA"};
  e.answer_index = 1;
  e.explanation = "eq. (22)";
  c.exercise = e;
  c.checks = {{"awca settles"}};
  l.steps = {a, b, c};
  return l;
}

// A key pressed while `target` has the focus (the shortcuts' context is the focus widget).
void press(MainWindow& w, QWidget* target, Qt::Key key) {
  w.activateWindow();
  (void)QTest::qWaitForWindowActive(&w);  // offscreen: active at once
  target->setFocus(Qt::OtherFocusReason);
  QTest::keyClick(target, key);
}

// The set a step shows: applyStep's, with the focus of its views as the focus mode.
ParamSet stepSet(const lesson::Lesson& l, int step) {
  ParamSet p = lesson::applyStep(lesson::lessonBaseSet(), l, step);
  for (const lesson::PlotView& v : l.steps[static_cast<size_t>(step)].views)
    for (AwMode m : allModes())
      if (!v.focus.empty() && name(m) == v.focus) p.anti_windup.mode = m;
  return p;
}

bool dockShown(MainWindow& w, const char* id) {
  QDockWidget* d = w.plotDock(id);
  return d && !d->isHidden();
}

// The step's set is on screen, its views applied.
void expectStep(TestWindow& w, const lesson::Lesson& l, int step) {
  ASSERT_TRUE(w.waitCurrent());
  const ParamSet want = stepSet(l, step);
  EXPECT_TRUE(sameParams(w->document()->params(), want)) << "step " << step + 1;
  EXPECT_EQ(w->lesson()->step(), step);
  EXPECT_TRUE(w->lesson()->pane()->stepLabel()->text().contains(
      QStringLiteral("Step %1 of %2").arg(step + 1).arg(l.steps.size())));
  QCoreApplication::processEvents();
  for (const lesson::PlotView& v : l.steps[static_cast<size_t>(step)].views) {
    PlotPanel* p = w->plot(QString::fromStdString(v.plot));
    ASSERT_NE(p, nullptr);
    QCPAxisRect* r = p->plot()->axisRect();
    const QCPRange x = r->axis(QCPAxis::atBottom)->range(), y = r->axis(QCPAxis::atLeft)->range();
    if (LessonSession::equalAxes(p->id()) && v.x_range && v.y_range) {
      // Equally scaled: the x range in sight, the y range centred (its extent follows the
      // plot's aspect ratio as the layout settles).
      EXPECT_LE(x.lower, v.x_range->first + 1e-9);
      EXPECT_GE(x.upper, v.x_range->second - 1e-9);
      EXPECT_NEAR(y.center(), 0.5 * (v.y_range->first + v.y_range->second),
                  1e-6 * (v.y_range->second - v.y_range->first));
      continue;
    }
    if (v.x_range) {
      EXPECT_DOUBLE_EQ(x.lower, v.x_range->first);
      EXPECT_DOUBLE_EQ(x.upper, v.x_range->second);
    }
    if (v.y_range) {
      EXPECT_DOUBLE_EQ(y.lower, v.y_range->first);
      EXPECT_DOUBLE_EQ(y.upper, v.y_range->second);
    }
  }
}

TEST(Lesson, OpeningAppliesEachStepAndPageKeysWalkTheSteps) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  const lesson::Lesson l = testLesson();
  QString err;
  ASSERT_TRUE(w->lesson()->open(l, 0, &err)) << err.toStdString();
  expectStep(w, l, 0);
  EXPECT_EQ(w->selectedModes(), (std::vector<std::string>{"linear", "saturated"}));
  EXPECT_TRUE(dockShown(*w, "distortion"));
  EXPECT_TRUE(dockShown(*w, "actuation"));
  EXPECT_FALSE(dockShown(*w, "nyquist"));
  EXPECT_TRUE(w->workspacePlot()->isHidden()) << "the workspace is not one of the step's plots";
  EXPECT_EQ(w->lesson()->annotationCount(), 4) << "an arrow and a band, each with its text";
  EXPECT_TRUE(w->lesson()->dock()->isVisible());
  EXPECT_EQ(w->lesson()->pane()->titleLabel()->text(), "A test lesson");

  // Next by the button, then by Page Down on a plot; Back by Page Up on the pane.
  w->lesson()->pane()->nextButton()->click();
  expectStep(w, l, 1);
  EXPECT_EQ(w->lesson()->annotationCount(), 0) << "the step's annotations go with it";
  EXPECT_FALSE(w->workspacePlot()->isHidden());
  EXPECT_TRUE(dockShown(*w, "comparison"));
  EXPECT_FALSE(dockShown(*w, "distortion"));
  press(*w, w->plot("comparison")->plot(), Qt::Key_PageDown);
  expectStep(w, l, 2);
  EXPECT_FALSE(w->lesson()->pane()->nextButton()->isEnabled()) << "the last step";
  press(*w, w->lesson()->pane()->textBrowser(), Qt::Key_PageUp);
  expectStep(w, l, 1);
  press(*w, w->lesson()->pane()->nextButton(), Qt::Key_PageUp);
  expectStep(w, l, 0);
  w->lesson()->pane()->backButton()->click();  // disabled at the first step
  EXPECT_EQ(w->lesson()->step(), 0);

  // The checks ran on a worker thread and are marked.
  ASSERT_TRUE(waitFor([&] { return w->lesson()->checksDone(); }));
  ASSERT_EQ(w->lesson()->checkResults().size(), 1u);
  EXPECT_TRUE(w->lesson()->checkResults()[0].passed) << w->lesson()->checkResults()[0].reason;
  QListWidget* checks = w->lesson()->pane()->checksList();
  ASSERT_EQ(checks->count(), 1);
  EXPECT_TRUE(checks->item(0)->text().startsWith(QStringLiteral("✓")));

  // Reset step drops the student's change.
  ParamSet changed = w->document()->params();
  changed.controller.D = 0.8;
  w->document()->change(changed, "D");
  ASSERT_TRUE(w.waitCurrent());
  w->lesson()->pane()->resetButton()->click();
  expectStep(w, l, 0);
}

TEST(Lesson, LeavingRestoresTheUsersSetFileHistoryAndLayout) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  const QString path = w.dir.filePath("mine.json");
  ASSERT_TRUE(w->saveFile(path));
  ParamSet mine = w->document()->params();
  mine.controller.D = 0.95;
  w->document()->change(mine, "D");
  mine.anti_windup.T1 = 0.006;
  w->document()->change(mine, "T1");
  ASSERT_TRUE(w.waitCurrent());
  QUndoStack* userStack = w->document()->undoStack();
  userStack->undo();  // one step to redo, too
  mine = w->document()->params();
  const int count = userStack->count(), index = userStack->index();
  const bool modified = w->document()->modified();
  const auto modes = w->selectedModes();
  PlotPanel* nyq = w->plot("nyquist");
  nyq->plot()->xAxis->setRange(-3.5, 0.5);
  nyq->holdView();
  nyq->redraw();
  const bool nyquistShown = dockShown(*w, "nyquist");

  ASSERT_TRUE(w->lesson()->open(testLesson(), 0));
  ASSERT_TRUE(w.waitCurrent());
  EXPECT_FALSE(dockShown(*w, "nyquist"));
  EXPECT_FALSE(w->document()->undoStack() == userStack) << "the lesson has its own history";
  ParamSet tweak = w->document()->params();
  tweak.controller.D = 1.4;
  w->document()->change(tweak, "D");  // the student's change, undoable in the lesson
  EXPECT_EQ(w->document()->undoStack()->count(), 1);
  EXPECT_EQ(w->document()->filePath(), path);

  w->lesson()->pane()->closeButton()->click();
  EXPECT_FALSE(w->lesson()->active());
  EXPECT_TRUE(sameParams(w->document()->params(), mine));
  EXPECT_EQ(w->document()->filePath(), path);
  EXPECT_EQ(w->document()->undoStack(), userStack);
  EXPECT_EQ(userStack->count(), count);
  EXPECT_EQ(userStack->index(), index);
  EXPECT_EQ(w->document()->modified(), modified);
  EXPECT_EQ(w->selectedModes(), modes);
  EXPECT_EQ(dockShown(*w, "nyquist"), nyquistShown);
  EXPECT_FALSE(w->workspacePlot()->isHidden());
  EXPECT_FALSE(w->lesson()->dock()->isVisible());
  ASSERT_TRUE(w.waitCurrent());
  QCoreApplication::processEvents();
  EXPECT_DOUBLE_EQ(nyq->plot()->xAxis->range().lower, -3.5) << "the user's view again";
  EXPECT_DOUBLE_EQ(nyq->plot()->xAxis->range().upper, 0.5);

  // Closing the dock leaves the lesson too.
  ASSERT_TRUE(w->lesson()->open(testLesson(), 1));
  w->lesson()->dock()->close();
  EXPECT_FALSE(w->lesson()->active());
  EXPECT_TRUE(sameParams(w->document()->params(), mine));
}

TEST(Lesson, AnExerciseRevealsTheResultOnlyOnceAnswered) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  ASSERT_TRUE(w->lesson()->open(testLesson(), 2));
  ASSERT_TRUE(w.waitCurrent());
  LessonPane* pane = w->lesson()->pane();
  EXPECT_FALSE(w->lesson()->revealed());
  EXPECT_EQ(w->lesson()->coveredPlots(), QStringList{"velocity_locus"});
  EXPECT_TRUE(pane->exerciseBox()->isVisible());
  EXPECT_FALSE(pane->checksList()->isVisible()) << "the check marks wait for the answer";
  ASSERT_TRUE(waitFor([&] { return w->lesson()->checksDone(); }));
  EXPECT_FALSE(pane->checksList()->isVisible()) << "even when the checks are done";

  pane->checkAnswerButton()->click();  // no answer yet
  EXPECT_FALSE(w->lesson()->revealed());
  EXPECT_FALSE(w->lesson()->coveredPlots().isEmpty());

  auto* wrong = pane->findChild<QRadioButton*>("lesson_choice_0");
  ASSERT_NE(wrong, nullptr);
  wrong->click();
  pane->checkAnswerButton()->click();
  EXPECT_TRUE(w->lesson()->revealed());
  EXPECT_TRUE(w->lesson()->coveredPlots().isEmpty());
  EXPECT_TRUE(pane->checksList()->isVisible());
  EXPECT_TRUE(pane->verdictLabel()->text().contains("AWCA")) << "the right answer is said";
  EXPECT_TRUE(pane->verdictLabel()->text().contains("eq. (22)")) << "with its explanation";
  EXPECT_FALSE(pane->checkAnswerButton()->isEnabled());

  // Back on the step: unanswered again.
  w->lesson()->resetStep();
  EXPECT_FALSE(w->lesson()->revealed());
  EXPECT_FALSE(w->lesson()->coveredPlots().isEmpty());
  auto* right = pane->findChild<QRadioButton*>("lesson_choice_1");
  ASSERT_NE(right, nullptr);
  right->click();
  pane->checkAnswerButton()->click();
  EXPECT_TRUE(pane->verdictLabel()->text().contains(QStringLiteral("Right")));
}

TEST(Lesson, ABadStepIsRefusedNamingTheFieldAndChangesNothing) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  const ParamSet before = w->document()->params();
  lesson::Lesson l = testLesson();
  l.steps[1].params = nlohmann::json::object({{"anti_windup.T2", 0.5}});  // T2 >= T1
  QString err;
  EXPECT_FALSE(w->lesson()->open(l, 1, &err));
  EXPECT_TRUE(err.contains("anti_windup.T2")) << err.toStdString();
  EXPECT_FALSE(w->lesson()->active());
  EXPECT_TRUE(sameParams(w->document()->params(), before));
  EXPECT_FALSE(w->lesson()->openNameOrFile("no-such-lesson", 0, &err));
  EXPECT_TRUE(err.contains("no-such-lesson"));
}

TEST(Lesson, EveryBuiltInLessonOpensAndWalksItsSteps) {
  const auto& lessons = lesson::builtinLessons();
  ASSERT_GE(lessons.size(), 6u);
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  for (const lesson::Lesson& l : lessons) {
    SCOPED_TRACE(l.id);
    QString err;
    ASSERT_TRUE(w->lesson()->openNameOrFile(QString::fromStdString(l.id), 0, &err))
        << err.toStdString();
    for (int s = 0; s < static_cast<int>(l.steps.size()); ++s) {
      expectStep(w, l, s);
      press(*w, w->lesson()->pane()->textBrowser(), Qt::Key_PageDown);
    }
    w->lesson()->close();
  }
}

TEST(Theory, EveryPlotsQuestionMarkOpensItsExplanationWithItsEquation) {
  TestWindow w;
  std::vector<PlotPanel*> plots = w->plots();
  plots.push_back(w->sweepPanel()->sweepPlot());
  ASSERT_EQ(plots.size(), 8u);
  for (PlotPanel* p : plots) {
    SCOPED_TRACE(p->id().toStdString());
    auto* button = p->findChild<QToolButton*>("theory_button");
    ASSERT_NE(button, nullptr);
    button->click();
    auto* popup = p->findChild<TheoryPopup*>("theory_popup");
    ASSERT_NE(popup, nullptr);
    EXPECT_TRUE(popup->isVisible());
    const QString text = popup->browser()->toPlainText();
    EXPECT_GT(text.size(), 400);
    EXPECT_TRUE(text.contains(QRegularExpression(R"(eq\. \(?\d+)"))) << "names its equation";
    for (const char* part : {"What it shows", "Equation", "How to read it", "Try this"})
      EXPECT_TRUE(text.contains(part)) << part;
    popup->close();
  }
  EXPECT_TRUE(theoryFor("distortion").html.contains("d(t) = dist"));
  EXPECT_TRUE(theoryFor("distortion").html.contains("eq. 23"));
  EXPECT_TRUE(theoryFor("comparison").html.contains("divided by the value"));
  EXPECT_TRUE(theoryFor("nyquist").html.contains("−1/N"));
}

TEST(Presentation, HidesThePanelsScalesThePlotsAndEscapeRestores) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QDockWidget* params = w->findChild<QDockWidget*>("dock_params");
  ASSERT_NE(params, nullptr);
  ASSERT_TRUE(params->isVisible());
  PlotPanel* act = w->plot("actuation");
  const double tick = act->plot()->xAxis->tickLabelFont().pointSizeF();
  const double legend = act->plot()->legend->font().pointSizeF();
  ASSERT_GT(act->plot()->graphCount(), 0);
  const double pen = std::max(1.0, act->plot()->graph(0)->pen().widthF());

  QTest::mouseClick(w->plot("distortion")->plot(), Qt::LeftButton);
  PresentationMode* pm = w->presentation();
  pm->setScale(1.5);
  QTest::keyClick(w.window.get(), Qt::Key_F5);
  ASSERT_TRUE(pm->active());
  EXPECT_EQ(pm->shownPlots(), (QStringList{"distortion", "actuation"}));
  EXPECT_FALSE(params->isVisible());
  EXPECT_FALSE(w->plotDock("nyquist")->isVisible());
  EXPECT_TRUE(act->isVisible());
  EXPECT_TRUE(w->plot("distortion")->isVisible());
  act->redrawNow();
  EXPECT_NEAR(act->plot()->xAxis->tickLabelFont().pointSizeF(), 1.5 * tick, 1e-9);
  EXPECT_NEAR(act->plot()->legend->font().pointSizeF(), 1.5 * legend, 1e-9);
  EXPECT_NEAR(act->plot()->graph(0)->pen().widthF(), 1.5 * pen, 1e-9);

  QTest::keyClick(w.window.get(), Qt::Key_Escape);
  EXPECT_FALSE(pm->active());
  EXPECT_TRUE(params->isVisible());
  EXPECT_TRUE(w->plotDock("nyquist")->isVisible());
  EXPECT_EQ(w->centralWidget(), static_cast<QWidget*>(w->workspacePlot()));
  EXPECT_EQ(act->parentWidget(), w->plotDock("actuation"));
  act->redrawNow();
  EXPECT_DOUBLE_EQ(act->plot()->xAxis->tickLabelFont().pointSizeF(), tick);
  EXPECT_DOUBLE_EQ(act->plot()->legend->font().pointSizeF(), legend);

  // With a lesson: the step's plots and its title.
  ASSERT_TRUE(w->lesson()->open(testLesson(), 1));
  QTest::keyClick(w.window.get(), Qt::Key_F5);
  EXPECT_EQ(pm->shownPlots(), (QStringList{"workspace", "comparison"}));
  press(*w, w->plot("comparison")->plot(), Qt::Key_PageUp);
  EXPECT_EQ(w->lesson()->step(), 0);
  EXPECT_EQ(pm->shownPlots(), (QStringList{"distortion", "actuation"}));
  QTest::keyClick(w.window.get(), Qt::Key_Escape);
  EXPECT_FALSE(pm->active());
  EXPECT_TRUE(w->lesson()->dock()->isVisible());
}

// The view of each axis rect of `id`'s plot.
std::vector<QCPRange> views(MainWindow& w, const char* id) {
  std::vector<QCPRange> out;
  for (QCPAxisRect* r : w.plot(id)->plot()->axisRects())
    out.push_back(r->axis(QCPAxis::atBottom)->range()),
        out.push_back(r->axis(QCPAxis::atLeft)->range());
  return out;
}

TEST(Presentation, AnExerciseIsAnsweredOnTheCoverAndTheStateIsShared) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  LessonSession* ls = w->lesson();
  PresentationMode* pm = w->presentation();
  pm->setScale(1.5);
  ASSERT_TRUE(ls->open(testLesson(), 2));
  ASSERT_TRUE(w.waitCurrent());
  LessonPane* pane = ls->pane();
  // Docked: the cover asks, the pane answers.
  ExerciseCover* cover = ls->cover("velocity_locus");
  ASSERT_NE(cover, nullptr);
  EXPECT_FALSE(cover->hasControls());
  EXPECT_TRUE(cover->hintLabel()->text().contains("Lesson pane"));
  pane->findChild<QRadioButton*>("lesson_choice_0")->click();  // chosen, not yet checked

  QTest::keyClick(w.window.get(), Qt::Key_F5);
  ASSERT_TRUE(pm->active());
  EXPECT_FALSE(pane->isVisible()) << "the pane is hidden in presentation mode";
  EXPECT_EQ(ls->coveredPlots(), QStringList{"velocity_locus"});
  ASSERT_TRUE(cover->isVisible());
  ASSERT_TRUE(cover->hasControls()) << "the cover carries the answer controls";
  EXPECT_TRUE(cover->checkAnswerButton()->isVisible());
  EXPECT_NEAR(cover->font().pointSizeF(), QApplication::font().pointSizeF() * 1.15 * 1.5, 1e-6)
      << "scaled with the presentation";
  auto* c0 = cover->findChild<QRadioButton*>("predict_choice_0");
  auto* c1 = cover->findChild<QRadioButton*>("predict_choice_1");
  ASSERT_NE(c0, nullptr);
  ASSERT_NE(c1, nullptr);
  EXPECT_TRUE(c0->isVisible());
  EXPECT_TRUE(c0->isChecked()) << "the pane's unfinished answer is on the cover";
  QCoreApplication::processEvents();  // the cover's layout
  for (QWidget* part : {static_cast<QWidget*>(cover->checkAnswerButton()),
                        static_cast<QWidget*>(c1), static_cast<QWidget*>(cover->textLabel())}) {
    const QRect g(part->mapTo(cover, QPoint(0, 0)), part->size());
    EXPECT_TRUE(cover->rect().contains(g)) << part->objectName().toStdString() << " in sight";
  }
  EXPECT_GE(cover->checkAnswerButton()->width(), cover->checkAnswerButton()->sizeHint().width())
      << "the button's text not clipped";

  c1->click();
  cover->checkAnswerButton()->click();
  EXPECT_TRUE(ls->revealed());
  EXPECT_TRUE(ls->coveredPlots().isEmpty());
  EXPECT_TRUE(pane->verdictLabel()->text().contains("Right")) << "the pane's box shows it too";
  EXPECT_FALSE(pane->checkAnswerButton()->isEnabled());
  EXPECT_EQ(pane->choiceIndex(), 1);
  auto* caption = w->findChild<QLabel*>("presentation_caption");
  ASSERT_NE(caption, nullptr);
  EXPECT_TRUE(caption->text().contains("Right")) << caption->text().toStdString();
  EXPECT_TRUE(caption->text().contains("eq. (22)")) << "with the explanation";

  // The step again: unanswered, the cover's controls again; no answer given: still covered.
  ls->resetStep();
  ASSERT_TRUE(pm->active());
  EXPECT_FALSE(ls->revealed());
  ASSERT_TRUE(cover->isVisible());
  EXPECT_TRUE(cover->hasControls());
  EXPECT_FALSE(caption->text().contains("Right"));
  cover->checkAnswerButton()->click();
  EXPECT_FALSE(ls->revealed());
  EXPECT_TRUE(cover->hintLabel()->text().contains("Give an answer first"));
  press(*w, cover->checkAnswerButton(), Qt::Key_Escape);  // Escape while the cover has the focus
  ASSERT_FALSE(pm->active());
  EXPECT_TRUE(cover->isVisible());
  EXPECT_FALSE(cover->hasControls()) << "docked again: the pane answers";
  EXPECT_NEAR(cover->font().pointSizeF(), QApplication::font().pointSizeF() * 1.15, 1e-6);
  // Answered in the pane: no cover in presentation mode either.
  pane->findChild<QRadioButton*>("lesson_choice_0")->click();
  pane->checkAnswerButton()->click();
  EXPECT_TRUE(ls->revealed());
  QTest::keyClick(w.window.get(), Qt::Key_F5);
  ASSERT_TRUE(pm->active());
  EXPECT_TRUE(ls->coveredPlots().isEmpty());
  QTest::keyClick(w.window.get(), Qt::Key_Escape);

  // A number in its unit, typed on the cover and entered.
  lesson::Lesson l = testLesson();
  lesson::Exercise& e = *l.steps[2].exercise;
  e.kind = "number";
  e.choices.clear();
  e.answer = 12;
  e.tolerance = 2;
  e.unit = "ms";
  ASSERT_TRUE(ls->open(l, 2));
  QTest::keyClick(w.window.get(), Qt::Key_F5);
  ASSERT_TRUE(pm->active());
  ASSERT_TRUE(cover->hasControls());
  ASSERT_NE(cover->numberEdit(), nullptr);
  EXPECT_TRUE(cover->numberEdit()->isVisible());
  bool unitShown = false;
  for (QLabel* label : cover->findChildren<QLabel*>())
    unitShown = unitShown || (label->text() == "ms" && label->isVisible());
  EXPECT_TRUE(unitShown) << "the unit beside the field";
  QTest::keyClicks(cover->numberEdit(), "11");
  QTest::keyClick(cover->numberEdit(), Qt::Key_Return);
  EXPECT_TRUE(ls->revealed());
  EXPECT_EQ(pane->numberEdit()->text(), "11");
  EXPECT_TRUE(pane->verdictLabel()->text().contains("Right"));
  QTest::keyClick(w.window.get(), Qt::Key_Escape);
}

TEST(Presentation, PageKeysWalkTheStepsWhateverHasTheFocus) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  const lesson::Lesson l = testLesson();
  ASSERT_TRUE(w->lesson()->open(l, 0));
  QTest::keyClick(w.window.get(), Qt::Key_F5);
  ASSERT_TRUE(w->presentation()->active());
  press(*w, w.window.get(), Qt::Key_PageDown);  // the window, no plot, has the focus
  expectStep(w, l, 1);
  press(*w, w->plot("comparison")->plot(), Qt::Key_PageDown);
  expectStep(w, l, 2);
  ExerciseCover* cover = w->lesson()->cover("velocity_locus");
  ASSERT_NE(cover, nullptr);
  ASSERT_TRUE(cover->hasControls());
  press(*w, cover->checkAnswerButton(), Qt::Key_PageUp);  // a clicker while a cover has it
  expectStep(w, l, 1);
  QTest::keyClick(w.window.get(), Qt::Key_Escape);
  ASSERT_FALSE(w->presentation()->active());
  press(*w, w->plot("comparison")->plot(), Qt::Key_PageUp);  // docked: as before
  expectStep(w, l, 0);
}

TEST(Presentation, EnteringAndLeavingKeepTheStepsViews) {
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  const lesson::Lesson l = testLesson();
  ASSERT_TRUE(w->lesson()->open(l, 0));
  expectStep(w, l, 0);
  const auto before = views(*w, "distortion");
  QTest::keyClick(w.window.get(), Qt::Key_F5);
  ASSERT_TRUE(w->presentation()->active());
  ASSERT_TRUE(w->plot("distortion")->isVisible());
  QCoreApplication::processEvents();
  expectStep(w, l, 0);
  EXPECT_EQ(views(*w, "distortion"), before);
  QTest::keyClick(w.window.get(), Qt::Key_Escape);
  QCoreApplication::processEvents();
  expectStep(w, l, 0);
  EXPECT_EQ(views(*w, "distortion"), before);

  // A step without a view of a plot on the stage: that plot is fitted to its data.
  press(*w, w->plot("distortion")->plot(), Qt::Key_PageDown);
  expectStep(w, l, 1);
  PlotPanel* ws = w->plot("workspace");
  ws->plot()->xAxis->setRange(5, 6);  // nothing drawn there
  QTest::keyClick(w.window.get(), Qt::Key_F5);
  QCoreApplication::processEvents();
  expectStep(w, l, 1);  // the comparison's view
  EXPECT_LT(ws->plot()->xAxis->range().upper, 5) << "the workspace fitted again";
  QTest::keyClick(w.window.get(), Qt::Key_Escape);
  QCoreApplication::processEvents();
  expectStep(w, l, 1);
}

TEST(Lesson, ALessonsPlainStringsAreShownAsPlainTextNeverRichText) {
  // A title, a step title or a choice with <img src="/dev/zero"> (the parser refuses such
  // markup in the rich-text fields, not in the plain ones): shown literally, so that Qt never
  // loads the file (reading /dev/zero would hang the studio).
  const QString img = QStringLiteral("<img src=\"/dev/zero\">");
  nlohmann::json j = {{"title", (img + "Rich <b>title</b>").toStdString()},
                      {"steps",
                       {{{"title", (img + "step").toStdString()},
                         {"text", "plain"},
                         {"exercise",
                          {{"question", "which?"},
                           {"kind", "choice"},
                           {"choices", {(img + "a").toStdString(), "b"}},
                           {"answer", 1},
                           {"explanation", "b"}}}}}}};
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString path = dir.filePath("rich.json");
  {
    QFile f(path);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(QByteArray::fromStdString(j.dump()));
  }
  TestWindow w;
  ASSERT_TRUE(w.waitCurrent());
  QString err;
  ASSERT_TRUE(w->lesson()->openNameOrFile(path, 0, &err)) << err.toStdString();
  auto* pane = w->findChild<LessonPane*>("lesson_pane");
  ASSERT_NE(pane, nullptr);
  auto* title = pane->findChild<QLabel*>("lesson_title");
  ASSERT_NE(title, nullptr);
  EXPECT_EQ(title->textFormat(), Qt::PlainText);
  EXPECT_TRUE(title->text().contains(img));
  int choiceLabels = 0;
  for (QLabel* l : pane->findChildren<QLabel*>())
    if (l->text().startsWith(img)) {
      EXPECT_EQ(l->textFormat(), Qt::PlainText) << l->text().toStdString();
      ++choiceLabels;
    }
  EXPECT_GE(choiceLabels, 1);
  // The presentation caption escapes them inside its rich text.
  EXPECT_TRUE(w->lesson()->caption().contains("&lt;img")) << w->lesson()->caption().toStdString();
  EXPECT_FALSE(w->lesson()->caption().contains(img));
}

}  // namespace
}  // namespace fivebar::ui::test
