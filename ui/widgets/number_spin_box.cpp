#include "ui/widgets/number_spin_box.h"

#include <QKeyEvent>
#include <QLineEdit>
#include <QRegularExpression>
#include <cmath>

namespace fivebar::ui {
namespace {

QString numberText(double v) {
  return QString::number(v, 'g', 6);
}

}  // namespace

NumberSpinBox::NumberSpinBox(QWidget* parent) : QDoubleSpinBox(parent) {
  connect(lineEdit(), &QLineEdit::textEdited, this, [this] { refusedShown_ = false; });
}

std::optional<double> NumberSpinBox::parse(const QString& text, const QLocale& locale) {
  QString s = text.trimmed();
  s.remove(QChar(' '));
  s.replace(QChar(0x2212), QChar('-'));  // − (minus sign)
  const QString dec = locale.decimalPoint();
  if (dec != QStringLiteral(".")) s.replace(dec, QStringLiteral("."));
  // Digits, one '.', an optional exponent: nothing else (no group separators, no units).
  static const QRegularExpression number(R"(^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$)");
  if (!number.match(s).hasMatch()) return std::nullopt;
  bool ok = false;
  const double v = QLocale::c().toDouble(s, &ok);
  if (!ok || !std::isfinite(v)) return std::nullopt;
  return v;
}

void NumberSpinBox::setNameAndUnit(const QString& name, const QString& unit) {
  name_ = name;
  unit_ = unit;
}

QString NumberSpinBox::refusal(const QString& text) const {
  const QString unit = unit_.isEmpty() ? QString() : " " + unit_;
  const auto v = parse(text, locale());
  if (!v)
    return tr("%1: \"%2\" is not a number (e.g. %3, %4 or 1e-3%5)")
        .arg(name_, text.trimmed(), QStringLiteral("7.5"), locale().toString(7.5), unit);
  // The value the spin box would keep (rounded to the decimals it shows).
  const double q = std::pow(10.0, decimals());
  const double r = std::round(*v * q) / q;
  if (r < minimum())
    return tr("%1 = %2%3 is below the bound %4%3")
        .arg(name_, numberText(*v), unit, numberText(minimum()));
  if (r > maximum())
    return tr("%1 = %2%3 is above the bound %4%3")
        .arg(name_, numberText(*v), unit, numberText(maximum()));
  return {};
}

void NumberSpinBox::showValue(double display) {
  // Already shown: nothing to do (QAbstractSpinBox repaints at every setValue, and the panel
  // shows every field again after each change).
  const QString text = textFromValue(display);
  if (!refusedShown_ && text == textFromValue(value()) && lineEdit()->text() == text &&
      display >= minimum() && display <= maximum())
    return;
  setValue(display);
  refusedShown_ = false;
  if (lineEdit()->text() != textFromValue(value())) lineEdit()->setText(textFromValue(value()));
}

QValidator::State NumberSpinBox::validate(QString& input, int& /*pos*/) const {
  // Never Invalid: a keystroke is never dropped; what cannot be applied is refused on Enter.
  return refusal(input).isEmpty() ? QValidator::Acceptable : QValidator::Intermediate;
}

double NumberSpinBox::valueFromText(const QString& text) const {
  return parse(text, locale()).value_or(value());
}

void NumberSpinBox::fixup(QString& /*input*/) const {
  // Nothing is corrected behind the user's back (the base would clamp or revert).
}

void NumberSpinBox::keyPressEvent(QKeyEvent* event) {
  if (event->key() == Qt::Key_Return || event->key() == Qt::Key_Enter) {
    const QString text = lineEdit()->text();
    const QString why = refusal(text);
    if (!why.isEmpty()) {
      refusedShown_ = true;
      emit refused(why);
      event->accept();
      return;
    }
    QDoubleSpinBox::keyPressEvent(event);  // interprets the text: valueChanged
    emit committed();
    return;
  }
  if (event->key() == Qt::Key_Escape) {
    refusedShown_ = false;
    lineEdit()->setText(textFromValue(value()));
    emit cancelled();
    event->accept();
    return;
  }
  QDoubleSpinBox::keyPressEvent(event);
}

void NumberSpinBox::focusOutEvent(QFocusEvent* event) {
  const QString text = lineEdit()->text();
  const QString why = refusal(text);
  QDoubleSpinBox::focusOutEvent(event);  // applies a valid entry, shows the value otherwise
  if (!why.isEmpty() && text != textFromValue(value())) {
    // Kept where the user typed it, with the reason.
    lineEdit()->setText(text);
    refusedShown_ = true;
    emit refused(why);
  }
}

}  // namespace fivebar::ui
