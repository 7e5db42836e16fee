#pragma once
// The spin box of a NumberEditor: what the user types is read in the field's displayed unit, as
// a plain or scientific number ("7.5", "7,5" in a locale whose decimal separator is ',', "1e-3",
// "−2"): the locale's decimal separator and '.' are both accepted. What is not a number, or lies
// outside the field's domain, is not dropped or silently clamped: it stays in the field and
// refused() says why (the editor frames it red). Enter commits and reports committed(); Escape
// reverts to the last value and reports cancelled().

#include <QDoubleSpinBox>
#include <optional>

namespace fivebar::ui {

class NumberSpinBox : public QDoubleSpinBox {
  Q_OBJECT

 public:
  explicit NumberSpinBox(QWidget* parent = nullptr);

  /// `text` as a number: the locale's decimal separator or '.', optional exponent, optional sign
  /// ('-', '+' or U+2212). Empty when it is not a number (or not finite).
  static std::optional<double> parse(const QString& text, const QLocale& locale);
  /// Why `text` cannot be applied (empty: it can): not a number, or outside [minimum, maximum].
  /// `name` and `unit` name the field in the reason.
  QString refusal(const QString& text) const;
  void setNameAndUnit(const QString& name, const QString& unit);
  /// True while the text shown is not the value (a refused entry kept in the field).
  bool holdsRefused() const { return refusedShown_; }
  /// Shows `display` (a refused entry kept in the field goes).
  void showValue(double display);

  QValidator::State validate(QString& input, int& pos) const override;
  double valueFromText(const QString& text) const override;
  void fixup(QString& input) const override;

 signals:
  /// An entry could not be applied; the text stays in the field.
  void refused(const QString& reason);
  /// Enter applied the text (or it was the value already).
  void committed();
  /// Escape: the field shows the value again.
  void cancelled();

 protected:
  void keyPressEvent(QKeyEvent* event) override;
  void focusOutEvent(QFocusEvent* event) override;

 private:
  QString name_, unit_;
  bool refusedShown_ = false;
};

}  // namespace fivebar::ui
