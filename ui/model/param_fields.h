#pragma once
// The editable fields of a parameter set as data: what the parameters panel shows (label, unit,
// range, scale, equation) and how each reads and writes the ParamSet. Keys are the dotted paths
// that ParamError::field() uses ("controller.D"), so an error lands on its widget.

#include <QString>
#include <QStringList>
#include <functional>
#include <vector>

#include "core/params/param_set.hpp"

namespace fivebar::ui {

enum class FieldKind { Number, Choice, Flag };

struct ParamField {
  FieldKind kind = FieldKind::Number;
  QString key;      ///< dotted path, as in ParamError::field()
  QString group;    ///< Controller, Anti-windup, Saturation, Scenario, Plant, Governor (…)
  QString label;    ///< rich text ("T<sub>1</sub>")
  QString tooltip;  ///< names the equation
  // Number: the panel shows value * scale in `unit`.
  QString unit;
  double scale = 1.0;
  double sliderMin = 0, sliderMax = 1;  ///< slider span (display units)
  double spinMin = 0, spinMax = 1;      ///< what can be typed (display units, the domain)
  bool logScale = false;
  int decimals = 3;
  std::function<double(const ParamSet&)> get;
  std::function<void(ParamSet&, double)> set;
  // Choice: values as stored, labels as shown.
  QStringList choices, choiceLabels;
  std::function<QString(const ParamSet&)> getChoice;
  std::function<void(ParamSet&, const QString&)> setChoice;
  // Flag
  std::function<bool(const ParamSet&)> getFlag;
  std::function<void(ParamSet&, bool)> setFlag;
};

/// Every field in panel order.
const std::vector<ParamField>& paramFields();
const ParamField* findField(const QString& key);
/// The field that shows an error of ParamError::field() `errorField` ("robot.tau_max[1]" ->
/// "robot.tau_max", "scenario.segments[2].to" -> "scenario.builtin"); empty when none.
QString fieldForError(const QString& errorField);
/// The label without markup ("T<sub>1</sub>" -> "T_1").
QString plainLabel(const ParamField& f);
/// The group names in panel order.
QStringList paramGroups();
/// The group of the path-speed governor's fields (governor.*), enabled with governor.enabled.
inline constexpr const char* kGovernorGroup = "Governor (beyond the paper)";
/// A ParamError text with dotted paths replaced by the fields' plain labels.
QString friendlyError(const QString& message);

}  // namespace fivebar::ui
