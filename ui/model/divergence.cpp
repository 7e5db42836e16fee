#include "ui/model/divergence.h"

#include <QObject>
#include <QStringList>
#include <cmath>

namespace fivebar::ui {

DivergeCause divergeCause(const std::string& reason) {
  const auto has = [&reason](const char* s) { return reason.find(s) != std::string::npos; };
  if (has("singularity margin")) return DivergeCause::Singularity;
  if (has("left its workspace") || has("left the workspace")) return DivergeCause::Workspace;
  if (has("exceeds simulation.diverge_error")) return DivergeCause::ErrorGrew;
  if (has("not finite") || has("no longer finite")) return DivergeCause::NotFinite;
  if (has("came apart")) return DivergeCause::Plant;
  return DivergeCause::Other;
}

QString causeName(DivergeCause c) {
  switch (c) {
    case DivergeCause::Singularity:
      return QObject::tr("singularity margin");
    case DivergeCause::Workspace:
      return QObject::tr("left the workspace");
    case DivergeCause::ErrorGrew:
      return QObject::tr("error grew");
    case DivergeCause::NotFinite:
      return QObject::tr("output not finite");
    case DivergeCause::Plant:
      return QObject::tr("plant failed");
    case DivergeCause::Other:
      break;
  }
  return QObject::tr("stopped");
}

QString causeMeaning(DivergeCause c) {
  switch (c) {
    case DivergeCause::Singularity:
    case DivergeCause::Workspace:
      return QObject::tr(
          "the path is infeasible at this speed (the robot overshot the path; slow it down or "
          "raise u_max)");
    case DivergeCause::ErrorGrew:
    case DivergeCause::NotFinite:
      return QObject::tr("the loop is unstable (the position error grew)");
    case DivergeCause::Plant:
      return QObject::tr("the simulated mechanism failed (see the details)");
    case DivergeCause::Other:
      break;
  }
  return QObject::tr("see the details");
}

QString divergenceLabel(const Metrics& m) {
  if (!m.diverged) return {};
  return QObject::tr("diverged: %1 at t = %2 s")
      .arg(causeName(divergeCause(m.reason)))
      .arg(m.t_diverged, 0, 'f', 3);
}

QString divergenceMessage(const std::vector<std::pair<QString, Metrics>>& runs) {
  QStringList parts, meanings;
  std::vector<DivergeCause> seen;
  for (const auto& [mode, m] : runs) {
    if (!m.diverged) continue;
    const DivergeCause c = divergeCause(m.reason);
    parts << QObject::tr("%1 diverged at t = %2 s (%3)")
                 .arg(mode)
                 .arg(m.t_diverged, 0, 'f', 3)
                 .arg(causeName(c));
    if (std::find(seen.begin(), seen.end(), c) == seen.end()) {
      seen.push_back(c);
      meanings << causeName(c) + ": " + causeMeaning(c);
    }
  }
  if (parts.isEmpty()) return {};
  return parts.join(QStringLiteral("  ·  ")) + QStringLiteral(" — ") + meanings.join("; ");
}

}  // namespace fivebar::ui
