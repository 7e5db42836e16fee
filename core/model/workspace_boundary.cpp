#include "core/model/workspace_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include "core/model/fivebar.hpp"

namespace fivebar {
namespace {

std::string geometryKey(const RobotParams& r) {
  std::ostringstream s;
  s.precision(17);
  for (int i = 0; i < 2; ++i)
    s << r.A[i].x() << ',' << r.A[i].y() << ',' << r.crank[i] << ',' << r.rod[i] << ','
      << r.working_mode[i] << ';';
  s << r.assembly_mode << ',' << r.min_leg_sin << ',' << r.min_rod_sin;
  return s.str();
}

}  // namespace

WorkspaceBoundary computeWorkspaceBoundary(const RobotParams& robot, int n) {
  const FiveBar fb(robot);
  WorkspaceBoundary w;
  // Every reachable point is within crank + rod of both motors.
  const double R0 = robot.crank[0] + robot.rod[0], R1 = robot.crank[1] + robot.rod[1];
  const double xlo = std::max(robot.A[0].x() - R0, robot.A[1].x() - R1);
  const double xhi = std::min(robot.A[0].x() + R0, robot.A[1].x() + R1);
  const double ylo = std::max(robot.A[0].y() - R0, robot.A[1].y() - R1);
  const double yhi = std::min(robot.A[0].y() + R0, robot.A[1].y() + R1);
  // One cell of margin so that the boundary closes inside the grid.
  w.nx = w.ny = std::max(n, 8);
  w.dx = (xhi - xlo) / (w.nx - 3);
  w.dy = (yhi - ylo) / (w.ny - 3);
  w.x0 = xlo - w.dx;
  w.y0 = ylo - w.dy;
  w.ok.assign(static_cast<size_t>(w.nx) * w.ny, 0);
  const auto at = [&](int i, int j) { return Vec2(w.x0 + i * w.dx, w.y0 + j * w.dy); };
  w.lo = Vec2(1e9, 1e9);
  w.hi = Vec2(-1e9, -1e9);
  for (int j = 1; j < w.ny - 1; ++j)
    for (int i = 1; i < w.nx - 1; ++i) {
      const Vec2 p = at(i, j);
      if (fb.poseOk(p)) {
        w.ok[static_cast<size_t>(j) * w.nx + i] = 1;
        w.lo = w.lo.cwiseMin(p);
        w.hi = w.hi.cwiseMax(p);
      }
    }
  if (w.lo.x() > w.hi.x()) {
    w.lo = w.hi = Vec2::Zero();
    return w;
  }

  // Marching squares. A crossing lies on a grid edge, identified by (cell corner, direction):
  // horizontal edge (i,j)-(i+1,j) -> 2 (j nx + i), vertical edge (i,j)-(i,j+1) -> 2 (j nx + i) + 1.
  const auto edgeId = [&](int i, int j, bool vertical) {
    return 2 * (static_cast<long>(j) * w.nx + i) + (vertical ? 1 : 0);
  };
  std::unordered_map<long, Vec2> point;  // refined crossing of each edge
  const auto crossing = [&](int i, int j, bool vertical) -> long {
    const long id = edgeId(i, j, vertical);
    if (point.count(id)) return id;
    Vec2 a = at(i, j), b = vertical ? at(i, j + 1) : at(i + 1, j);
    bool aOk = w.inside(i, j);
    for (int it = 0; it < 12; ++it) {  // bisection on poseOk: 1/4096 of a cell
      const Vec2 m = 0.5 * (a + b);
      if (fb.poseOk(m) == aOk)
        a = m;
      else
        b = m;
    }
    point[id] = 0.5 * (a + b);
    return id;
  };
  std::unordered_map<long, std::vector<long>> adj;
  const auto link = [&](long e1, long e2) {
    adj[e1].push_back(e2);
    adj[e2].push_back(e1);
  };
  for (int j = 0; j + 1 < w.ny; ++j)
    for (int i = 0; i + 1 < w.nx; ++i) {
      const bool c0 = w.inside(i, j), c1 = w.inside(i + 1, j), c2 = w.inside(i + 1, j + 1),
                 c3 = w.inside(i, j + 1);
      const int code = c0 | (c1 << 1) | (c2 << 2) | (c3 << 3);
      if (code == 0 || code == 15) continue;
      // Edges: bottom (i,j)h, right (i+1,j)v, top (i,j+1)h, left (i,j)v.
      const auto B = [&] { return crossing(i, j, false); };
      const auto Rt = [&] { return crossing(i + 1, j, true); };
      const auto T = [&] { return crossing(i, j + 1, false); };
      const auto L = [&] { return crossing(i, j, true); };
      switch (code) {
        case 1:
        case 14:
          link(L(), B());
          break;
        case 2:
        case 13:
          link(B(), Rt());
          break;
        case 3:
        case 12:
          link(L(), Rt());
          break;
        case 4:
        case 11:
          link(Rt(), T());
          break;
        case 6:
        case 9:
          link(B(), T());
          break;
        case 7:
        case 8:
          link(L(), T());
          break;
        case 5:
          link(L(), T());
          link(B(), Rt());
          break;  // saddles: keep the ok corners apart
        case 10:
          link(L(), B());
          link(Rt(), T());
          break;
        default:
          break;
      }
    }
  // Chain the segments into polylines.
  std::map<long, bool> used;
  for (auto& [start, nb] : adj) {
    if (used[start]) continue;
    // Prefer open ends (degree 1) as starts; loops start anywhere.
    std::vector<Vec2> line{point[start]};
    used[start] = true;
    long prev = -1, cur = start;
    for (;;) {
      long next = -1;
      for (long c : adj[cur])
        if (c != prev && !used[c]) {
          next = c;
          break;
        }
      if (next < 0) {
        // Closed loop: back to the start.
        for (long c : adj[cur])
          if (c == start && c != prev) line.push_back(point[start]);
        break;
      }
      used[next] = true;
      line.push_back(point[next]);
      prev = cur;
      cur = next;
    }
    if (line.size() > 2) w.polylines.push_back(std::move(line));
  }
  return w;
}

std::shared_ptr<const WorkspaceBoundary> workspaceBoundary(const RobotParams& robot) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const WorkspaceBoundary>> cache;
  const std::string key = geometryKey(robot);
  {
    std::lock_guard lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  auto w = std::make_shared<const WorkspaceBoundary>(computeWorkspaceBoundary(robot));
  std::lock_guard lock(mutex);
  return cache.emplace(key, std::move(w)).first->second;
}

}  // namespace fivebar
