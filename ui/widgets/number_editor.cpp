#include "ui/widgets/number_editor.h"

#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QStyle>
#include <algorithm>
#include <cmath>

#include "ui/widgets/number_spin_box.h"

namespace fivebar::ui {
namespace {

int nextSession() {
  static int session = 0;
  return ++session;
}

}  // namespace

NumberEditor::NumberEditor(const ParamField& field, int labelWidth, QWidget* parent)
    : QFrame(parent), field_(field) {
  setObjectName("editor_" + field_.key);
  setProperty("invalid", false);
  setToolTip(field_.tooltip);
  auto* grid = new QGridLayout(this);
  grid->setContentsMargins(4, 1, 4, 1);
  grid->setHorizontalSpacing(6);
  grid->setVerticalSpacing(0);

  auto* label = new QLabel(field_.label, this);
  label->setTextFormat(Qt::RichText);
  label->setMinimumWidth(labelWidth);
  label->setToolTip(field_.tooltip);

  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setObjectName("slider_" + field_.key);
  slider_->setRange(0, kSliderSteps);
  slider_->setPageStep(kSliderSteps / 20);
  slider_->setSingleStep(kSliderSteps / 200);
  slider_->setMinimumWidth(80);
  slider_->setToolTip(field_.tooltip +
                      (field_.logScale ? tr("\n(logarithmic slider)") : QString()) +
                      tr("\nShift+drag: %1× finer").arg(kFineFactor));
  slider_->installEventFilter(this);

  auto* spin = new NumberSpinBox(this);
  spin->setNameAndUnit(plainLabel(field_), field_.unit);
  spin_ = spin;
  spin_->setObjectName("spin_" + field_.key);
  spin_->setRange(field_.spinMin, field_.spinMax);
  spin_->setDecimals(field_.decimals);
  spin_->setKeyboardTracking(false);
  spin_->setAccelerated(true);
  spin_->setStepType(QAbstractSpinBox::AdaptiveDecimalStepType);
  spin_->setMinimumWidth(84);
  spin_->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
  spin_->setToolTip(
      field_.tooltip +
      tr("\nrange %1 … %2 %3").arg(field_.spinMin).arg(field_.spinMax).arg(field_.unit));

  auto* unit = new QLabel(field_.unit, this);
  unit->setMinimumWidth(fontMetrics().horizontalAdvance(QStringLiteral("N m s/rad")) / 2 + 8);

  errorLabel_ = new QLabel(this);
  errorLabel_->setObjectName("error_" + field_.key);
  errorLabel_->setWordWrap(true);
  errorLabel_->setStyleSheet(QStringLiteral("color: #b00000; font-size: 8pt;"));
  errorLabel_->setVisible(false);

  grid->addWidget(label, 0, 0);
  grid->addWidget(slider_, 0, 1);
  grid->addWidget(spin_, 0, 2);
  grid->addWidget(unit, 0, 3);
  fix_ = new QPushButton(this);
  fix_->setObjectName("fix_" + field_.key);
  fix_->setVisible(false);
  fix_->setAutoDefault(false);
  connect(fix_, &QPushButton::clicked, this, &NumberEditor::fixRequested);

  grid->addWidget(errorLabel_, 1, 0, 1, 4);
  grid->addWidget(fix_, 2, 0, 1, 4, Qt::AlignRight);
  grid->setColumnStretch(1, 1);

  connect(slider_, &QSlider::sliderPressed, this, [this] { session_ = nextSession(); });
  connect(slider_, &QSlider::sliderReleased, this, [this] {
    fineX_ = -1;
    // The release ends the drag: the value was already reported while dragging.
    session_ = 0;
  });
  connect(slider_, &QSlider::valueChanged, this, [this](int pos) {
    const double display = fromSlider(pos);
    {
      const QSignalBlocker block(spin_);
      spin_->setValue(display);
    }
    emit edited(display / field_.scale, slider_->isSliderDown() ? session_ : 0);
  });
  connect(spin, &NumberSpinBox::refused, this, [this](const QString& why) {
    setError(why);
    entryError_ = true;
  });
  connect(spin, &NumberSpinBox::committed, this, [this] {
    if (entryError_) setError({});
    emit committed();
  });
  connect(spin, &NumberSpinBox::cancelled, this, [this] {
    if (entryError_) setError({});
    emit committed();
  });
  connect(spin_, &QDoubleSpinBox::valueChanged, this, [this](double display) {
    if (entryError_) setError({});
    {
      const QSignalBlocker block(slider_);
      slider_->setValue(toSlider(display));
    }
    emit edited(display / field_.scale, 0);
  });
}

bool NumberEditor::eventFilter(QObject* watched, QEvent* event) {
  if (watched != slider_ || event->type() != QEvent::MouseMove || !slider_->isSliderDown())
    return QFrame::eventFilter(watched, event);
  auto* me = static_cast<QMouseEvent*>(event);
  const int x = static_cast<int>(me->position().x());
  if (!(me->modifiers() & Qt::ShiftModifier)) {
    if (fineX_ < 0) return false;
    // Shift released: the coarse drag takes over again (the handle follows the mouse).
    fineX_ = -1;
    return false;
  }
  if (fineX_ < 0) {
    fineX_ = x;
    fineAnchor_ = slider_->value();
  }
  const double perPx = static_cast<double>(kSliderSteps) / std::max(1, slider_->width());
  slider_->setSliderPosition(
      std::clamp(fineAnchor_ + static_cast<int>(std::lround((x - fineX_) * perPx / kFineFactor)), 0,
                 kSliderSteps));
  return true;
}

int NumberEditor::toSlider(double display) const {
  double f;
  if (field_.logScale) {
    const double lo = std::log(std::max(field_.sliderMin, 1e-300)), hi = std::log(field_.sliderMax);
    f = (std::log(std::max(display, 1e-300)) - lo) / (hi - lo);
  } else {
    f = (display - field_.sliderMin) / (field_.sliderMax - field_.sliderMin);
  }
  if (!std::isfinite(f)) f = 0;
  return static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * kSliderSteps));
}

double NumberEditor::fromSlider(int pos) const {
  const double f = static_cast<double>(pos) / kSliderSteps;
  double v;
  if (field_.logScale)
    v = field_.sliderMin * std::pow(field_.sliderMax / field_.sliderMin, f);
  else
    v = field_.sliderMin + f * (field_.sliderMax - field_.sliderMin);
  // Round to what the spin box shows, so that slider and document agree.
  const double q = std::pow(10.0, field_.decimals);
  return std::round(v * q) / q;
}

void NumberEditor::setValue(double si) {
  const double display = si * field_.scale;
  const QSignalBlocker b1(slider_), b2(spin_);
  static_cast<NumberSpinBox*>(spin_)->showValue(display);
  slider_->setValue(toSlider(display));
}

double NumberEditor::value() const {
  return spin_->value() / field_.scale;
}

void NumberEditor::setError(const QString& reason) {
  entryError_ = false;
  if (reason.isEmpty()) setFix({});
  if (reason == error_) return;
  error_ = reason;
  setProperty("invalid", !reason.isEmpty());
  errorLabel_->setText(reason);
  errorLabel_->setVisible(!reason.isEmpty());
  style()->unpolish(this);
  style()->polish(this);
  update();
}

void NumberEditor::setFix(const QString& text) {
  fix_->setText(text);
  fix_->setVisible(!text.isEmpty());
}

}  // namespace fivebar::ui
