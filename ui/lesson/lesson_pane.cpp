#include "ui/lesson/lesson_pane.h"

#include <QButtonGroup>
#include <QEvent>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QLocale>
#include <QPushButton>
#include <QRadioButton>
#include <QTextBrowser>
#include <QVBoxLayout>

namespace fivebar::ui {
namespace {

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

// A click on a choice's text clicks its radio button.
class ChoiceTextClick : public QObject {
 public:
  ChoiceTextClick(QLabel* text, QAbstractButton* button) : QObject(text), button_(button) {
    text->installEventFilter(this);
  }
  bool eventFilter(QObject* watched, QEvent* event) override {
    if (event->type() == QEvent::MouseButtonRelease && button_->isEnabled()) button_->click();
    return QObject::eventFilter(watched, event);
  }

 private:
  QAbstractButton* button_;
};

}  // namespace

QWidget* makeChoiceRow(const QString& text, int index, QButtonGroup* group,
                       const QString& objectName) {
  auto* row = new QWidget;
  auto* rl = new QHBoxLayout(row);
  rl->setContentsMargins(0, 0, 0, 0);
  auto* rb = new QRadioButton(row);
  rb->setObjectName(objectName);
  rb->setAccessibleName(text);
  auto* label = new QLabel(text, row);
  label->setTextFormat(Qt::PlainText);  // a lesson file's string: never rich text (no <img>)
  label->setWordWrap(true);
  label->setBuddy(rb);
  new ChoiceTextClick(label, rb);
  rl->addWidget(rb, 0, Qt::AlignTop);
  rl->addWidget(label, 1);
  group->addButton(rb, index);
  return row;
}

LessonPane::LessonPane(QWidget* parent) : QWidget(parent) {
  setObjectName("lesson_pane");
  auto* box = new QVBoxLayout(this);
  box->setContentsMargins(6, 6, 6, 6);
  title_ = new QLabel;
  title_->setObjectName("lesson_title");
  title_->setWordWrap(true);
  QFont tf = title_->font();
  tf.setBold(true);
  tf.setPointSizeF(tf.pointSizeF() * 1.25);
  title_->setFont(tf);
  box->addWidget(title_);
  stepLabel_ = new QLabel;
  stepLabel_->setObjectName("lesson_step");
  stepLabel_->setWordWrap(true);
  box->addWidget(stepLabel_);

  text_ = new QTextBrowser;
  text_->setObjectName("lesson_text");
  text_->setOpenExternalLinks(false);
  text_->setFocusPolicy(Qt::ClickFocus);
  box->addWidget(text_, 3);

  exercise_ = new QGroupBox(tr("Predict, then see"));
  exercise_->setObjectName("lesson_exercise");
  auto* ex = new QVBoxLayout(exercise_);
  question_ = new QLabel;
  question_->setWordWrap(true);
  question_->setTextFormat(Qt::RichText);
  ex->addWidget(question_);
  choiceBox_ = new QWidget;
  choiceLayout_ = new QVBoxLayout(choiceBox_);
  choiceLayout_->setContentsMargins(0, 0, 0, 0);
  choices_ = new QButtonGroup(this);
  ex->addWidget(choiceBox_);
  numberRow_ = new QWidget;
  auto* nr = new QHBoxLayout(numberRow_);
  nr->setContentsMargins(0, 0, 0, 0);
  number_ = new QLineEdit;
  number_->setObjectName("lesson_number");
  number_->setPlaceholderText(tr("your estimate"));
  unit_ = new QLabel;
  unit_->setTextFormat(Qt::PlainText);
  nr->addWidget(number_, 1);
  nr->addWidget(unit_);
  ex->addWidget(numberRow_);
  checkAnswer_ = new QPushButton(tr("Check answer"));
  checkAnswer_->setObjectName("lesson_check_answer");
  ex->addWidget(checkAnswer_);
  verdict_ = new QLabel;
  verdict_->setObjectName("lesson_verdict");
  verdict_->setWordWrap(true);
  verdict_->setTextFormat(Qt::RichText);
  ex->addWidget(verdict_);
  box->addWidget(exercise_);

  checksTitle_ = new QLabel(tr("<b>Checks</b> (the engine's results at this step)"));
  box->addWidget(checksTitle_);
  checks_ = new QListWidget;
  checks_->setObjectName("lesson_checks");
  checks_->setWordWrap(true);
  checks_->setFocusPolicy(Qt::NoFocus);
  box->addWidget(checks_, 1);

  auto* nav = new QHBoxLayout;
  back_ = new QPushButton(tr("◀ Back"));
  back_->setToolTip(tr("The previous step (Page Up)"));
  next_ = new QPushButton(tr("Next ▶"));
  next_->setToolTip(tr("The next step (Page Down)"));
  reset_ = new QPushButton(tr("Reset step"));
  reset_->setToolTip(tr("The step's parameters and views again"));
  close_ = new QPushButton(tr("Close"));
  close_->setToolTip(tr("Leave the lesson: your own parameter set, layout and views again"));
  for (QPushButton* b : {back_, next_, reset_, close_}) nav->addWidget(b);
  box->addLayout(nav);

  connect(next_, &QPushButton::clicked, this, &LessonPane::nextRequested);
  connect(back_, &QPushButton::clicked, this, &LessonPane::backRequested);
  connect(reset_, &QPushButton::clicked, this, &LessonPane::resetRequested);
  connect(close_, &QPushButton::clicked, this, &LessonPane::closeRequested);
  connect(checkAnswer_, &QPushButton::clicked, this, [this] {
    const QString given = currentAnswer();
    if (given.isEmpty()) {
      verdict_->setText(tr("<i>Give an answer first.</i>"));
      return;
    }
    emit answerGiven(given);
  });
  connect(number_, &QLineEdit::returnPressed, checkAnswer_, &QPushButton::click);
}

void LessonPane::showStep(const lesson::Lesson& l, int index) {
  const lesson::Step& s = l.steps.at(static_cast<size_t>(index));
  title_->setTextFormat(Qt::PlainText);  // the lesson's title: a plain string of the file
  title_->setText(q(l.title));
  stepLabel_->setText(tr("Step %1 of %2: <b>%3</b>")
                          .arg(index + 1)
                          .arg(l.steps.size())
                          .arg(q(s.title).toHtmlEscaped()));
  text_->setHtml(q(s.text));
  back_->setEnabled(index > 0);
  next_->setEnabled(index + 1 < static_cast<int>(l.steps.size()));

  for (QAbstractButton* b : choices_->buttons()) choices_->removeButton(b);
  for (QWidget* row : choiceRows_) delete row;
  choiceRows_.clear();
  number_->clear();
  verdict_->clear();
  exercise_->setVisible(s.exercise.has_value());
  if (s.exercise) {
    const lesson::Exercise& e = *s.exercise;
    question_->setText(q(e.question));
    const bool choice = e.kind == "choice";
    choiceBox_->setVisible(choice);
    numberRow_->setVisible(!choice);
    for (size_t i = 0; choice && i < e.choices.size(); ++i) {
      QWidget* row = makeChoiceRow(q(e.choices[i]), static_cast<int>(i), choices_,
                                   QStringLiteral("lesson_choice_%1").arg(i));
      choiceLayout_->addWidget(row);
      choiceRows_.push_back(row);
    }
    unit_->setText(q(e.unit));
    checkAnswer_->setEnabled(true);
    number_->setEnabled(true);
  }
  checks_->clear();
  setChecksRevealed(!s.exercise.has_value());
}

QString LessonPane::currentAnswer() const {
  if (!choiceBox_->isHidden() && choices_->checkedId() >= 0)
    return QString::number(choices_->checkedId());
  if (numberRow_->isHidden()) return {};
  return answerText(number_->text());
}

QString LessonPane::answerText(const QString& numberText) {
  const QString text = numberText.trimmed();
  if (text.isEmpty()) return {};
  bool ok = false;
  double v = QLocale().toDouble(text, &ok);
  if (!ok) v = QLocale::c().toDouble(text, &ok);
  if (!ok) return {};
  return QString::number(v, 'g', 17);
}

int LessonPane::choiceIndex() const {
  return choiceBox_->isHidden() ? -1 : choices_->checkedId();
}

QString LessonPane::numberText() const {
  return numberRow_->isHidden() ? QString() : number_->text();
}

void LessonPane::setInput(int choice, const QString& numberText) {
  if (QAbstractButton* b = choices_->button(choice)) b->setChecked(true);
  if (!numberRow_->isHidden()) number_->setText(numberText);
}

void LessonPane::showVerdict(bool right, const QString& rightAnswer, const QString& explanation) {
  verdict_->setText(verdictHtml(right, rightAnswer, explanation));
  checkAnswer_->setEnabled(false);
  number_->setEnabled(false);
  for (QAbstractButton* b : choices_->buttons()) b->setEnabled(false);
}

QString LessonPane::verdictHtml(bool right, const QString& rightAnswer,
                                const QString& explanation) {
  return (right ? tr("<b style='color:#1a7f37'>✓ Right.</b> ")
                : tr("<b style='color:#b00000'>✗ Not quite:</b> the answer is %1. ")
                      .arg(rightAnswer.toHtmlEscaped())) +
         explanation;
}

void LessonPane::setChecksRevealed(bool revealed) {
  revealed_ = revealed;
  checks_->setVisible(revealed);
  checksTitle_->setText(revealed ? tr("<b>Checks</b> (the engine's results at this step)")
                                 : tr("<b>Checks</b>: shown once you have answered"));
}

void LessonPane::showChecksRunning() {
  checks_->clear();
  checks_->addItem(tr("… the engine is running the step's checks"));
}

void LessonPane::showChecks(const std::vector<lesson::CheckResult>& results) {
  checks_->clear();
  if (results.empty()) checks_->addItem(tr("(this step has no checks)"));
  for (const auto& r : results) {
    auto* item = new QListWidgetItem(
        QStringLiteral("%1  %2 — %3")
            .arg(r.passed ? QStringLiteral("✓") : QStringLiteral("✗"), q(r.expr), q(r.reason)));
    item->setForeground(r.passed ? QColor(0x1a, 0x7f, 0x37) : QColor(0xb0, 0x00, 0x00));
    item->setToolTip(q(r.reason));
    checks_->addItem(item);
  }
}

void LessonPane::showChecksError(const QString& error) {
  checks_->clear();
  auto* item = new QListWidgetItem(tr("✗ the checks could not run: %1").arg(error));
  item->setForeground(QColor(0xb0, 0x00, 0x00));
  checks_->addItem(item);
}

}  // namespace fivebar::ui
