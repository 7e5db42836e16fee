#pragma once
// Why a run stopped early, in the user's words. The simulator stops a run (Metrics::diverged,
// t_diverged, reason; core/sim/simulator.cpp) when the robot reaches a singularity margin, the
// mechanism leaves its workspace, the position error exceeds simulation.diverge_error, or the
// controller's output is no longer finite. The first two say the path is infeasible at this
// speed (the robot overshoots the path into the margin: slower, or a larger u_max); the last two
// say the loop is unstable (the error grew).

#include <QString>
#include <utility>
#include <vector>

#include "core/sim/metrics.hpp"

namespace fivebar::ui {

enum class DivergeCause { Singularity, Workspace, ErrorGrew, NotFinite, Plant, Other };

/// The cause the reason text of a diverged run names.
DivergeCause divergeCause(const std::string& reason);
/// Short: "singularity margin", "left the workspace", "error grew", ...
QString causeName(DivergeCause c);
/// What the cause means: "the path is infeasible at this speed", "the loop is unstable".
QString causeMeaning(DivergeCause c);
/// For a legend: "diverged: singularity margin at t = 0.590 s" (empty unless diverged).
QString divergenceLabel(const Metrics& m);
/// For the status bar, the runs that diverged (mode label, metrics): "Saturated diverged at t =
/// 0.590 s (singularity margin) · ... — singularity margin: the path is infeasible at this
/// speed". Empty when none diverged.
QString divergenceMessage(const std::vector<std::pair<QString, Metrics>>& runs);

}  // namespace fivebar::ui
