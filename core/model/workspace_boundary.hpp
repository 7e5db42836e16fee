#pragma once
// The workspace of a robot as the paper's Fig. 8 shows it: the region where FiveBar::poseOk
// holds (reachable, clear of both singularity margins), sampled on a grid, and its boundary
// traced by marching squares with every crossing refined by bisection on poseOk.
// Computed once per robot geometry (cached).

#include <cstdint>
#include <memory>
#include <vector>

#include "core/model/robot_params.hpp"

namespace fivebar {

struct WorkspaceBoundary {
  double x0 = 0, y0 = 0;  ///< grid origin (m), cell centres at x0 + i dx
  double dx = 0, dy = 0;
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> ok;  ///< ny rows of nx: 1 where poseOk
  std::vector<std::vector<Vec2>>
      polylines;  ///< the boundary (closed loops repeat their first point)
  Vec2 lo = Vec2::Zero(), hi = Vec2::Zero();  ///< bounding box of the ok region (m)
  bool inside(int i, int j) const { return ok[static_cast<size_t>(j) * nx + i] != 0; }
};

/// Computes the workspace of `robot` on an n x n grid (no cache).
WorkspaceBoundary computeWorkspaceBoundary(const RobotParams& robot, int n = 181);
/// The same, cached per geometry (thread-safe).
std::shared_ptr<const WorkspaceBoundary> workspaceBoundary(const RobotParams& robot);

}  // namespace fivebar
