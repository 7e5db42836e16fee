// fivebar workspace: the robot's workspace as the studio draws it (core/model/workspace_boundary):
// the region where every pose is reachable and clear of both singularity margins, its bounding
// box, and the boundary as polylines (CSV or JSON on request).
#include <iomanip>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/command.hpp"
#include "core/io/param_files.hpp"
#include "core/model/workspace_boundary.hpp"

namespace fivebar::cli {
namespace {

struct WorkspaceOpts {
  std::string params, csv, json;
  int grid = 181;
};

int doWorkspace(const WorkspaceOpts& o) {
  const ParamSet p = loadParams(o.params);
  if (o.grid < 11 || o.grid > 2001)
    throw ParamError("--grid", "in [11, 2001]", std::to_string(o.grid));
  const WorkspaceBoundary w = computeWorkspaceBoundary(p.robot, o.grid);
  size_t cells = 0, points = 0;
  for (std::uint8_t c : w.ok) cells += c;
  for (const auto& l : w.polylines) points += l.size();
  std::cout << std::fixed << std::setprecision(4)
            << "workspace of the robot (reachable, |sin| margins " << p.robot.min_leg_sin << " / "
            << p.robot.min_rod_sin << "):\n"
            << "  bounding box  x in [" << w.lo.x() << ", " << w.hi.x() << "] m, y in [" << w.lo.y()
            << ", " << w.hi.y() << "] m\n"
            << "  area          " << std::setprecision(5)
            << static_cast<double>(cells) * w.dx * w.dy << " m^2 (" << cells << " of "
            << w.ok.size() << " grid cells of " << w.dx * 1e3 << " x " << w.dy * 1e3 << " mm)\n"
            << "  boundary      " << w.polylines.size() << " polylines, " << points << " points\n";
  if (!o.csv.empty()) {
    std::ostringstream s;
    s.precision(17);
    s << "polyline,x,y\n";
    for (size_t i = 0; i < w.polylines.size(); ++i)
      for (const Vec2& v : w.polylines[i]) s << i << "," << v.x() << "," << v.y() << "\n";
    writeFileAtomic(o.csv, s.str(), {o.params});
    std::cout << "wrote " << o.csv << "\n";
  }
  if (!o.json.empty()) {
    nlohmann::json j{{"lo", {w.lo.x(), w.lo.y()}},
                     {"hi", {w.hi.x(), w.hi.y()}},
                     {"grid", o.grid},
                     {"area", static_cast<double>(cells) * w.dx * w.dy},
                     {"polylines", nlohmann::json::array()}};
    for (const auto& l : w.polylines) {
      nlohmann::json pl = nlohmann::json::array();
      for (const Vec2& v : l) pl.push_back({v.x(), v.y()});
      j["polylines"].push_back(pl);
    }
    writeFileAtomic(o.json, j.dump() + "\n", {o.params});
    std::cout << "wrote " << o.json << "\n";
  }
  return kExitOk;
}

const Registrar reg([](CLI::App& app, std::vector<std::pair<CLI::App*, Action*>>& actions) {
  static WorkspaceOpts wo;
  static Action run = [] { return doWorkspace(wo); };
  CLI::App* w =
      app.add_subcommand("workspace", "the robot's workspace: bounding box, area and boundary");
  w->add_option("--params", wo.params, "parameter set (JSON); defaults if omitted");
  w->add_option("--grid", wo.grid, "grid points per side (default 181, as the studio)");
  w->add_option("--csv", wo.csv, "write the boundary polylines as CSV (polyline, x, y)");
  w->add_option("--json", wo.json, "write the bounding box, area and polylines as JSON");
  actions.emplace_back(w, &run);
});

}  // namespace
}  // namespace fivebar::cli
