#pragma once
// One colour, label and line style per anti-windup mode, the same in every plot and in the
// toolbar (the paper's Fig. 9-14 distinguish (a) linear, (b) saturated, (c) AWCA and AWCS).

#include <QColor>
#include <QIcon>
#include <QString>
#include <string>

#include "core/params/enums.hpp"

namespace fivebar::ui {

struct ModeStyle {
  QColor color;
  Qt::PenStyle pen = Qt::SolidLine;
  QString label;        ///< short label for legends ("AWCA")
  QString description;  ///< one line for tooltips
};

/// The style of a mode (allModes() names); unknown names get a neutral grey.
const ModeStyle& modeStyle(const std::string& mode);
inline QColor modeColor(const std::string& mode) {
  return modeStyle(mode).color;
}
inline QString modeLabel(const std::string& mode) {
  return modeStyle(mode).label;
}
/// A small filled swatch in the mode's colour (toolbar buttons, menus).
QIcon modeIcon(const std::string& mode);
// The studio keys its lanes by name (a lane may be the controller's, not a mode); the core's
// results carry the enum.
inline const ModeStyle& modeStyle(AwMode mode) {
  return modeStyle(name(mode));
}
inline QColor modeColor(AwMode mode) {
  return modeStyle(mode).color;
}
inline QString modeLabel(AwMode mode) {
  return modeStyle(mode).label;
}
inline QIcon modeIcon(AwMode mode) {
  return modeIcon(name(mode));
}

/// The colour of the reference trajectory and of limits.
QColor referenceColor();
QColor limitColor();

}  // namespace fivebar::ui
