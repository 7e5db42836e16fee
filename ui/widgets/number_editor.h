#pragma once
// One numeric parameter: label, slider (linear or logarithmic), spin box, unit, and the reason
// when the value is refused (red frame). Values are given and reported in SI units; the editor
// shows them scaled (e.g. s as ms).

#include <QFrame>

#include "ui/model/param_fields.h"

class QDoubleSpinBox;
class QLabel;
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

  QSlider* slider() const { return slider_; }
  QDoubleSpinBox* spinBox() const { return spin_; }

  static constexpr int kSliderSteps = 1000;

 signals:
  /// The user changed the value; `session` != 0 while a slider drag lasts (one undo step).
  void edited(double si, int session);

 private:
  int toSlider(double display) const;
  double fromSlider(int pos) const;

  ParamField field_;
  QSlider* slider_ = nullptr;
  QDoubleSpinBox* spin_ = nullptr;
  QLabel* errorLabel_ = nullptr;
  QString error_;
  int session_ = 0;
};

}  // namespace fivebar::ui
