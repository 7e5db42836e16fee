#pragma once
// One numeric parameter: label, slider (linear or logarithmic), spin box, unit, and the reason
// when the value is refused (red frame), with an optional one-click fix ("Raise T1 to 12 ms").
// Values are given and reported in SI units; the editor shows them scaled (e.g. s as ms), and
// what is typed is read in the unit shown (NumberSpinBox: "1e-3" in a field in ms is 1 µs).

#include <QFrame>

#include "ui/model/param_fields.h"

class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSlider;

namespace fivebar::ui {

class NumberEditor : public QFrame {
  Q_OBJECT

 public:
  NumberEditor(const ParamField& field, int labelWidth, QWidget* parent = nullptr);

  const ParamField& field() const { return field_; }
  /// Shows `si` without emitting edited().
  void setValue(double si);
  /// The value shown (SI).
  double value() const;
  /// Marks the editor invalid with `reason` (empty: valid again).
  void setError(const QString& reason);
  bool hasError() const { return !error_.isEmpty(); }
  const QString& errorText() const { return error_; }
  /// A button under the reason that offers a fix (empty: none); it emits fixRequested().
  void setFix(const QString& text);
  QPushButton* fixButton() const { return fix_; }

  QSlider* slider() const { return slider_; }
  QDoubleSpinBox* spinBox() const { return spin_; }

  static constexpr int kSliderSteps = 1000;
  /// Shift while dragging the slider: this many times finer (the value follows the mouse by a
  /// tenth of the groove's scale from where Shift took over).
  static constexpr int kFineFactor = 10;

 signals:
  /// The user changed the value; `session` != 0 while a slider drag lasts (one undo step).
  void edited(double si, int session);
  /// Enter applied the typed value (or Escape restored the shown one): the entry is over.
  void committed();
  void fixRequested();

 private:
  bool eventFilter(QObject* watched, QEvent* event) override;
  int toSlider(double display) const;
  double fromSlider(int pos) const;

  ParamField field_;
  QSlider* slider_ = nullptr;
  QDoubleSpinBox* spin_ = nullptr;
  QLabel* errorLabel_ = nullptr;
  QPushButton* fix_ = nullptr;
  QString error_;
  bool entryError_ = false;  // error_ is the spin box's own (not a number, out of the domain)
  int session_ = 0;
  // The fine drag: where it started (mouse x, slider position), -1: not fine.
  int fineX_ = -1, fineAnchor_ = 0;
};

}  // namespace fivebar::ui
