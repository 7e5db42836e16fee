#include "ui/lesson/exercise_cover.h"

#include <QApplication>
#include <QButtonGroup>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QVBoxLayout>

#include "ui/lesson/lesson_pane.h"

namespace fivebar::ui {
namespace {

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

}  // namespace

ExerciseCover::ExerciseCover(QWidget* plot) : QWidget(plot) {
  setObjectName("predict_cover");
  setAutoFillBackground(true);
  QPalette pal = palette();
  pal.setColor(QPalette::Window, QColor(250, 250, 250, 215));
  setPalette(pal);
  auto* outer = new QVBoxLayout(this);
  outer->addStretch(1);
  auto* row = new QHBoxLayout;
  row->addStretch(1);
  card_ = new QWidget;
  card_->setObjectName("predict_card");
  cardLayout_ = new QVBoxLayout(card_);
  cardLayout_->setContentsMargins(0, 0, 0, 0);
  text_ = new QLabel;
  text_->setObjectName("predict_text");
  text_->setWordWrap(true);
  text_->setAlignment(Qt::AlignCenter);
  text_->setTextFormat(Qt::RichText);
  cardLayout_->addWidget(text_);
  check_ = new QPushButton(tr("Check answer"));
  check_->setObjectName("predict_check_answer");
  check_->setToolTip(tr("Judge the answer and show the result (the plots and the checks)"));
  hint_ = new QLabel;
  hint_->setObjectName("predict_hint");
  hint_->setWordWrap(true);
  hint_->setAlignment(Qt::AlignCenter);
  hint_->setTextFormat(Qt::RichText);
  cardLayout_->addWidget(check_, 0, Qt::AlignHCenter);
  cardLayout_->addWidget(hint_);
  row->addWidget(card_, 8);
  row->addStretch(1);
  outer->addLayout(row);
  outer->addStretch(1);
  connect(check_, &QPushButton::clicked, this, [this] {
    const QString given = currentAnswer();
    if (given.isEmpty()) {
      hint_->setText(tr("<i>Give an answer first.</i>"));
      return;
    }
    emit answerGiven(given);
  });
}

void ExerciseCover::clearControls() {
  delete controlsBox_;
  controlsBox_ = nullptr;
  choices_ = nullptr;
  number_ = nullptr;
}

void ExerciseCover::setExercise(const lesson::Exercise& e, double scale, bool controls,
                                const QString& hint) {
  QFont font = QApplication::font();
  if (font.pointSizeF() > 0) font.setPointSizeF(font.pointSizeF() * 1.15 * scale);
  setFont(font);
  const int em = QFontMetrics(font).horizontalAdvance(QLatin1Char('m'));
  card_->setMaximumWidth(std::max(200, 46 * em));
  text_->setText(tr("<div align='center'><b style='font-size:%1pt'>Predict first</b><br>"
                    "<span style='font-size:%2pt'>%3</span></div>")
                     .arg(static_cast<int>(18 * scale))
                     .arg(static_cast<int>(12 * scale))
                     .arg(q(e.question)));
  clearControls();
  controls_ = controls;
  choiceKind_ = e.kind == "choice";
  check_->setVisible(controls);
  if (!controls) {
    hint_->setText(QStringLiteral("<span style='font-size:%1pt'>%2</span>")
                       .arg(static_cast<int>(9 * scale))
                       .arg(hint.toHtmlEscaped()));
    return;
  }
  hint_->clear();
  controlsBox_ = new QWidget;
  auto* box = new QVBoxLayout(controlsBox_);
  box->setContentsMargins(0, 0, 0, 0);
  if (choiceKind_) {
    choices_ = new QButtonGroup(controlsBox_);
    for (size_t i = 0; i < e.choices.size(); ++i)
      box->addWidget(makeChoiceRow(q(e.choices[i]), static_cast<int>(i), choices_,
                                   QStringLiteral("predict_choice_%1").arg(i)));
  } else {
    auto* nr = new QHBoxLayout;
    number_ = new QLineEdit;
    number_->setObjectName("predict_number");
    number_->setPlaceholderText(tr("your estimate"));
    number_->setMaximumWidth(14 * em);
    nr->addStretch(1);
    nr->addWidget(number_);
    auto* unit = new QLabel(q(e.unit));
    unit->setTextFormat(Qt::PlainText);
    nr->addWidget(unit);
    nr->addStretch(1);
    box->addLayout(nr);
    connect(number_, &QLineEdit::returnPressed, check_, &QPushButton::click);
  }
  cardLayout_->insertWidget(1, controlsBox_);
}

QString ExerciseCover::currentAnswer() const {
  if (!controls_) return {};
  if (choiceKind_) return choiceIndex() >= 0 ? QString::number(choiceIndex()) : QString();
  return LessonPane::answerText(numberText());
}

int ExerciseCover::choiceIndex() const {
  return choices_ ? choices_->checkedId() : -1;
}

QString ExerciseCover::numberText() const {
  return number_ ? number_->text() : QString();
}

void ExerciseCover::setInput(int choice, const QString& numberText) {
  if (choices_)
    if (QAbstractButton* b = choices_->button(choice)) b->setChecked(true);
  if (number_) number_->setText(numberText);
}

}  // namespace fivebar::ui
