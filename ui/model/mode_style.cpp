#include "ui/model/mode_style.h"

#include <QPainter>
#include <QPixmap>
#include <map>

namespace fivebar::ui {

const ModeStyle& modeStyle(const std::string& mode) {
  // Tableau-like hues, distinguishable for the common colour-vision deficiencies when combined
  // with the line styles.
  static const std::map<std::string, ModeStyle> styles{
      {"linear",
       {QColor(0x59, 0x59, 0x59), Qt::SolidLine, "linear",
        "(a) linear cascade without saturation: the reference behaviour"}},
      {"saturated",
       {QColor(0xd6, 0x27, 0x28), Qt::SolidLine, "saturated",
        "(b) linear cascade with saturation, no compensation (windup)"}},
      {"awcs",
       {QColor(0xff, 0x7f, 0x0e), Qt::DashDotLine, "AWCS",
        "single-axis anti-windup, eq. (13), (14), on each axis"}},
      {"awca",
       {QColor(0x1f, 0x77, 0xb4), Qt::DashLine, "AWCA",
        "(c) multi-axis anti-windup, eq. (18), (19), (25), gain-scheduled on axis k"}},
      {"clamping",
       {QColor(0x2c, 0xa0, 0x2c), Qt::SolidLine, "clamping",
        "conditional integration of the PI velocity controller"}},
      {"backcalc",
       {QColor(0x94, 0x67, 0xbd), Qt::SolidLine, "back-calc.",
        "back-calculation with tracking time constant T_t"}},
      {"vector",
       {QColor(0x8c, 0x56, 0x4b), Qt::SolidLine, "vector",
        "direction-preserving scaling of u with back-calculation"}},
  };
  static const ModeStyle unknown{QColor(0x7f, 0x7f, 0x7f), Qt::SolidLine, "?", ""};
  const auto it = styles.find(mode);
  return it == styles.end() ? unknown : it->second;
}

QIcon modeIcon(const std::string& mode) {
  // Drawn once per mode (its colour is the mode's; the metrics table and the comparison plot
  // ask at every study); the GUI thread's only.
  static std::map<std::string, QIcon> cache;
  if (const auto it = cache.find(mode); it != cache.end()) return it->second;
  QIcon icon;
  for (int size : {16, 24, 32, 48}) {
    QPixmap pm(size, size);
    pm.fill(Qt::transparent);
    QPainter p(&pm);
    p.setRenderHint(QPainter::Antialiasing);
    p.setPen(QPen(modeColor(mode).darker(130), size / 16.0));
    p.setBrush(modeColor(mode));
    const double m = size * 0.18;
    p.drawRoundedRect(QRectF(m, m, size - 2 * m, size - 2 * m), size * 0.15, size * 0.15);
    icon.addPixmap(pm);
  }
  cache.emplace(mode, icon);
  return icon;
}

QColor referenceColor() {
  return QColor(0x20, 0x20, 0x20);
}
QColor limitColor() {
  return QColor(0x80, 0x80, 0x80);
}

}  // namespace fivebar::ui
