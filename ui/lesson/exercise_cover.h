#pragma once
// The "Predict first" cover over a lesson step's plots (issue #16): the exercise's question, and
// in presentation mode (where the Lesson pane is hidden) the answer controls themselves: the
// choices or the number field with its unit, and "Check answer". The cover runs nothing: it
// reports the answer (answerGiven) and LessonSession judges it for the pane and the covers alike.

#include <QWidget>
#include <vector>

#include "core/lesson/lesson.hpp"

class QButtonGroup;
class QLabel;
class QLineEdit;
class QPushButton;
class QVBoxLayout;

namespace fivebar::ui {

class ExerciseCover : public QWidget {
  Q_OBJECT

 public:
  /// Covers `plot` (its whole rect; follows its size through LessonSession's filter).
  explicit ExerciseCover(QWidget* plot);

  /// Shows `e`'s question at `scale` (the presentation scale, 1 otherwise); with `controls` the
  /// answer controls too, else `hint` (where to answer).
  void setExercise(const lesson::Exercise& e, double scale, bool controls, const QString& hint);
  bool hasControls() const { return controls_; }

  /// The answer as Exercise::isRight() takes it (LessonPane::answerText); empty when none.
  QString currentAnswer() const;
  /// What the student chose (-1: nothing) or typed, to be shown in the pane as well.
  int choiceIndex() const;
  QString numberText() const;
  /// Presets the controls (the pane's unfinished answer).
  void setInput(int choice, const QString& numberText);

  QLabel* textLabel() const { return text_; }
  QButtonGroup* choices() const { return choices_; }
  QLineEdit* numberEdit() const { return number_; }
  QPushButton* checkAnswerButton() const { return check_; }
  QLabel* hintLabel() const { return hint_; }

 signals:
  void answerGiven(const QString& given);

 private:
  void clearControls();

  bool controls_ = false;
  bool choiceKind_ = false;
  QWidget* card_ = nullptr;
  QVBoxLayout* cardLayout_ = nullptr;
  QLabel* text_ = nullptr;
  QWidget* controlsBox_ = nullptr;
  QButtonGroup* choices_ = nullptr;
  QLineEdit* number_ = nullptr;
  QPushButton* check_ = nullptr;
  QLabel* hint_ = nullptr;
};

}  // namespace fivebar::ui
