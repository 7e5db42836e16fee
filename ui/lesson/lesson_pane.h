#pragma once
// The Lesson pane (issue #16): the lesson's title, "Step k of n", the step's text, the exercise
// box (predict, then see), the step's checks with ✓ or ✗ and the engine's reason, and Back,
// Next, Reset step and Close. It shows what LessonSession tells it and reports the student's
// actions; it runs nothing itself.

#include <QWidget>
#include <vector>

#include "core/lesson/lesson.hpp"

class QButtonGroup;
class QGroupBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QPushButton;
class QTextBrowser;
class QVBoxLayout;

namespace fivebar::ui {

class LessonPane : public QWidget {
  Q_OBJECT

 public:
  explicit LessonPane(QWidget* parent = nullptr);

  /// Shows step `index` of `l` (the exercise unanswered, the checks hidden until answered).
  void showStep(const lesson::Lesson& l, int index);
  /// The student's answer was judged.
  void showVerdict(bool right, const QString& rightAnswer, const QString& explanation);
  /// The checks: running, their results, or why they could not run.
  void showChecksRunning();
  void showChecks(const std::vector<lesson::CheckResult>& results);
  void showChecksError(const QString& error);
  /// Hides the checks until the exercise is answered.
  void setChecksRevealed(bool revealed);

  /// The answer as the contract's isRight() takes it: a choice's index, or the number in C
  /// notation (the locale's decimal separator accepted); empty when none is given.
  QString currentAnswer() const;
  /// A number typed in the exercise's unit, in C notation for isRight() (the locale's decimal
  /// separator accepted, then C's); empty when it is not a number.
  static QString answerText(const QString& numberText);
  /// "✓ Right." or "✗ Not quite: the answer is …", then the explanation (rich text).
  static QString verdictHtml(bool right, const QString& rightAnswer, const QString& explanation);
  /// What the student chose (-1: nothing) or typed so far; setInput shows an answer given on a
  /// "Predict first" cover (presentation mode) here too.
  int choiceIndex() const;
  QString numberText() const;
  void setInput(int choice, const QString& numberText);

  QLabel* titleLabel() const { return title_; }
  QLabel* stepLabel() const { return stepLabel_; }
  QTextBrowser* textBrowser() const { return text_; }
  QGroupBox* exerciseBox() const { return exercise_; }
  QButtonGroup* choices() const { return choices_; }
  QLineEdit* numberEdit() const { return number_; }
  QPushButton* checkAnswerButton() const { return checkAnswer_; }
  QLabel* verdictLabel() const { return verdict_; }
  QListWidget* checksList() const { return checks_; }
  QPushButton* nextButton() const { return next_; }
  QPushButton* backButton() const { return back_; }
  QPushButton* resetButton() const { return reset_; }
  QPushButton* closeButton() const { return close_; }

 signals:
  void nextRequested();
  void backRequested();
  void resetRequested();
  void closeRequested();
  void answerGiven(const QString& given);

 private:
  std::vector<QWidget*> choiceRows_;
  QLabel* title_ = nullptr;
  QLabel* stepLabel_ = nullptr;
  QTextBrowser* text_ = nullptr;
  QGroupBox* exercise_ = nullptr;
  QLabel* question_ = nullptr;
  QWidget* choiceBox_ = nullptr;
  QVBoxLayout* choiceLayout_ = nullptr;
  QButtonGroup* choices_ = nullptr;
  QWidget* numberRow_ = nullptr;
  QLineEdit* number_ = nullptr;
  QLabel* unit_ = nullptr;
  QPushButton* checkAnswer_ = nullptr;
  QLabel* verdict_ = nullptr;
  QLabel* checksTitle_ = nullptr;
  QListWidget* checks_ = nullptr;
  QPushButton* next_ = nullptr;
  QPushButton* back_ = nullptr;
  QPushButton* reset_ = nullptr;
  QPushButton* close_ = nullptr;
  bool revealed_ = false;
};

/// A choice of an exercise: a radio button (named `objectName`, id `index` in `group`) and its
/// text in a label that wraps (a long choice must not widen its box); a click on the text
/// chooses too.
QWidget* makeChoiceRow(const QString& text, int index, QButtonGroup* group,
                       const QString& objectName);

}  // namespace fivebar::ui
