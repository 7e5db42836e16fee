// The path-speed governor (issue #15, docs/governor.md):
//  - transparency: with the governor on and nothing saturating, every row (every column) and
//    the metrics are those of the run without it, bit for bit;
//  - the lookahead profile keeps the governed acceleration within (1 - reserve) u_max on its
//    grid, with sdot in [sdot_min, 1] and |sddot| <= sddot_max;
//  - the bounds of the issue with the governor on (AWCA, model and ideal plants): paper and
//    severe at 1.3x to 3x, and random line, arc and multi-part scenarios at random overloads in
//    [1.3, 3] (a fixed seed): no divergence, end-point overshoot <= 1 mm, lateral distortion
//    <= 0.1 mm;
//  - the end-point overshoot metric on hand-made rows;
//  - the governor section in the parameter set: absent from the JSON at its defaults (today's
//    files keep their text and hash), bounded, read back.
// FIVEBAR_GOVERNOR_TABLE=<dir> also writes the measurement table of docs/governor.md and the
// trace of severe at 2x to <dir> (Governor.MeasurementTable; skipped otherwise).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "control_test_util.hpp"
#include "core/common/error.hpp"
#include "core/control/governor.hpp"
#include "core/params/param_json.hpp"
#include "core/sim/metrics.hpp"
#include "core/sim/simulator.hpp"

namespace fivebar {
namespace {

using testing::customParams;
using testing::scenarioParams;

ParamSet governed(ParamSet p, GovernorMethod m = GovernorParams{}.method) {
  p.governor.enabled = true;
  p.governor.method = m;
  return p;
}

void expectSameRun(const RunResult& a, const RunResult& b, const std::string& what) {
  ASSERT_EQ(a.trace.rows.size(), b.trace.rows.size()) << what;
  for (size_t i = 0; i < a.trace.rows.size(); ++i)
    for (int c = 0; c < kNumCols; ++c)
      if (std::memcmp(&a.trace.rows[i][c], &b.trace.rows[i][c], sizeof(double)) != 0) {
        ADD_FAILURE() << what << ": row " << i << " column " << traceColumnNames()[c] << ": "
                      << a.trace.rows[i][c] << " vs " << b.trace.rows[i][c];
        return;
      }
  EXPECT_EQ(toJson(a.metrics).dump(), toJson(b.metrics).dump()) << what;
}

TEST(Governor, TransparentWhenNothingSaturates) {
  struct Case {
    ScenarioKind s;
    double speed;
  };
  for (const Case& c : {Case{ScenarioKind::Mild, 1.0}, Case{ScenarioKind::Paper, 0.8}})
    for (AwMode mode : {AwMode::Awca, AwMode::Awcs, AwMode::Saturated})
      for (PlantType plant : {PlantType::Ideal, PlantType::Model}) {
        ParamSet p = scenarioParams(c.s, mode, plant);
        p.scenario.speed_factor = c.speed;
        const RunResult off = simulate(p);
        const std::string what = name(c.s) + "/" + name(mode) + "/" + name(plant);
        ASSERT_EQ(off.metrics.t_sat, 0.0) << what << ": the case must not saturate";
        for (GovernorMethod m : {GovernorMethod::Online, GovernorMethod::Lookahead}) {
          const RunResult on = simulate(governed(p, m));
          expectSameRun(off, on, what + " governor " + name(m));
        }
      }
}

TEST(Governor, DisabledWritesSdotOne) {
  const RunResult r =
      simulate(scenarioParams(ScenarioKind::Severe, AwMode::Awca, PlantType::Model));
  for (const Trace::Row& row : r.trace.rows) ASSERT_EQ(row[kSdot], 1.0);
}

TEST(Governor, LookaheadProfileStaysInTheBox) {
  ParamSet p = scenarioParams(ScenarioKind::Severe, AwMode::Awca, PlantType::Model);
  p.scenario.speed_factor = 2.0;
  const Trajectory traj = Trajectory::fromScenario(p.scenario);
  const Vec2 U(20.0, 20.0);
  const double W = 20, zmin = 1e-4;
  const SpeedProfile prof = feasibleSpeedProfile(traj, U, W, 2.5e-4, zmin);
  ASSERT_GT(prof.z.size(), 100u);
  double zlow = 1;
  std::size_t cursor = 0;
  for (std::size_t k = 0; k + 1 < prof.z.size(); ++k) {
    const double z = prof.z[k], w = (prof.z[k + 1] - z) / (2 * prof.h);
    ASSERT_GE(z, zmin);
    ASSERT_LE(z, 1.0);
    ASSERT_LE(std::abs(w), W * (1 + 1e-9)) << k;
    const Reference r = traj.eval(static_cast<double>(k) * prof.h, cursor);
    const Vec2 acc = r.xdd * z + r.xd * w;
    ASSERT_LE(std::abs(acc.x()), U.x() * (1 + 1e-9) + 1e-9) << k;
    ASSERT_LE(std::abs(acc.y()), U.y() * (1 + 1e-9) + 1e-9) << k;
    zlow = std::min(zlow, z);
  }
  EXPECT_LT(zlow, 0.5);  // 2x severe is 3.2x u_max on its dominant axis: it must slow down
  EXPECT_GT(prof.traversalTime(), traj.duration());
  // The time-optimal bound (no reserve, no sddot bound, sdot free above 1) is shorter.
  const SpeedProfile topt = feasibleSpeedProfile(
      traj, Vec2(25, 25), std::numeric_limits<double>::infinity(), 2.5e-4, 0, 1e4);
  EXPECT_LT(topt.traversalTime(), prof.traversalTime());
}

TEST(Governor, SdotStaysBoundedAndRateLimited) {
  for (GovernorMethod m : {GovernorMethod::Online, GovernorMethod::Lookahead}) {
    ParamSet p = governed(scenarioParams(ScenarioKind::Severe, AwMode::Awca, PlantType::Model), m);
    p.scenario.speed_factor = 2.0;
    const RunResult r = simulate(p);
    ASSERT_FALSE(r.metrics.diverged) << name(m) << ": " << r.metrics.reason;
    double low = 1;
    for (size_t i = 0; i < r.trace.rows.size(); ++i) {
      const double s = r.trace.rows[i][kSdot];
      ASSERT_GE(s, p.governor.sdot_min) << i;
      ASSERT_LE(s, 1.0) << i;
      if (i > 0)
        ASSERT_LE(std::abs(s - r.trace.rows[i - 1][kSdot]),
                  p.governor.sddot_max * p.controller.Ts * (1 + 1e-6) + 1e-12)
            << name(m) << " row " << i;
      low = std::min(low, s);
    }
    EXPECT_LT(low, 0.9) << name(m);
    // The governed reference reaches the scenario's end: the run ends at rest on the end point.
    const Trace::Row& last = r.trace.rows.back();
    EXPECT_NEAR(last[kXref], 0.15, 1e-12);
    EXPECT_NEAR(last[kYref], 0.40, 1e-12);
  }
}

struct Bounds {
  double overshoot = 1e-3, lateral = 1e-4;
};

void expectBounds(const ParamSet& p, const std::string& what, const Bounds& b = {}) {
  const RunResult r = simulate(p, {}, {}, true, RunOptions{false, {}});
  ASSERT_FALSE(r.metrics.diverged) << what << ": " << r.metrics.reason;
  EXPECT_LE(r.metrics.overshoot, b.overshoot) << what;
  EXPECT_LE(r.metrics.d_lat_max, b.lateral) << what;
  EXPECT_TRUE(std::isfinite(r.metrics.cycle_time)) << what << ": never settles";
}

TEST(Governor, BuiltInScenariosUnderOverload) {
  for (ScenarioKind s : {ScenarioKind::Paper, ScenarioKind::Severe})
    for (PlantType plant : {PlantType::Model, PlantType::Ideal})
      for (double speed : {1.3, 1.6, 2.0, 2.5, 3.0}) {
        ParamSet p = governed(scenarioParams(s, AwMode::Awca, plant));
        p.scenario.speed_factor = speed;
        std::ostringstream what;
        what << name(s) << "/" << name(plant) << " at " << speed << "x";
        expectBounds(p, what.str());
      }
}

TEST(Governor, BulletPlantWithMismatch) {
  // Friction and a payload the controller does not know (as the golden Bullet runs); the same
  // bounds, measured 0.03 mm lateral and 0.01 mm overshoot (docs/governor.md).
  for (ScenarioKind s : {ScenarioKind::Paper, ScenarioKind::Severe}) {
    ParamSet p = governed(scenarioParams(s, AwMode::Awca, PlantType::Bullet));
    p.plant.mismatch.payload = 0.1;
    p.plant.mismatch.viscous_active = 0.01;
    p.plant.mismatch.coulomb_active = 0.02;
    p.scenario.speed_factor = 2.0;
    expectBounds(p, name(s) + "/bullet at 2x");
  }
}

TEST(Governor, BothAxesSaturatedAtOnce) {
  // The built-in diagonal: a 45 deg line at 1.6x, both axes saturate together without the
  // governor; the governor with AWCA keeps the bounds on the model and ideal plants.
  const ParamSet p = scenarioParams(ScenarioKind::Diagonal, AwMode::Awca, PlantType::Model);
  const RunResult off = simulate(p);
  const std::array<double, 2> sat = axisSaturationTime(off.trace, p.controller.Ts);
  EXPECT_GT(sat[0], 0.005);
  EXPECT_GT(sat[1], 0.005);
  for (PlantType plant : {PlantType::Model, PlantType::Ideal})
    for (double speed : {1.0, 2.0, 3.0}) {
      ParamSet q = governed(scenarioParams(ScenarioKind::Diagonal, AwMode::Awca, plant));
      q.scenario.speed_factor = speed;
      std::ostringstream what;
      what << "diagonal/" << name(plant) << " at " << speed << "x";
      expectBounds(q, what.str());
    }
}

/// Uniform in [a, b] from the raw mt19937 output (the same numbers with every standard library).
double uniform(std::mt19937& g, double a, double b) {
  return a + (b - a) * (static_cast<double>(g()) / 4294967296.0);
}

/// A random scenario of 1 to 3 motions (lines and arcs, with rests) inside the paper's region
/// of the workspace, checked against the workspace (redrawn until it fits).
ParamSet randomScenario(std::mt19937& g, PlantType plant) {
  const FiveBar robot{RobotParams{}};
  for (;;) {
    std::vector<SegmentSpec> segs{testing::rest(0.05)};
    const Vec2 start(uniform(g, -0.12, 0.12), uniform(g, 0.26, 0.38));
    Vec2 at = start;
    const int motions = 1 + static_cast<int>(g() % 3);
    for (int k = 0; k < motions; ++k) {
      if (g() % 2 == 0) {
        const Vec2 to(uniform(g, -0.14, 0.14), uniform(g, 0.25, 0.40));
        if ((to - at).norm() < 0.03) continue;
        segs.push_back(testing::line(to, 25.0));
        at = to;
      } else {
        const double r = uniform(g, 0.03, 0.07), phi = uniform(g, -3.1416, 3.1416);
        const Vec2 center = at + r * Vec2(std::cos(phi), std::sin(phi));
        const double angle = (g() % 2 ? 1 : -1) * uniform(g, 0.8, 3.0);
        segs.push_back(testing::arc(center, angle, 25.0));
        const double th = std::atan2(at.y() - center.y(), at.x() - center.x()) + angle;
        at = center + r * Vec2(std::cos(th), std::sin(th));
      }
      segs.push_back(testing::rest(k + 1 < motions ? 0.1 : 0.5));
    }
    if (segs.size() < 3) continue;
    ParamSet p = customParams(start, segs, AwMode::Awca, plant);
    p.scenario.speed_factor = uniform(g, 1.3, 3.0);
    try {
      Trajectory::fromScenario(p.scenario).check(robot);
    } catch (const ParamError&) {
      continue;
    }
    return governed(p);
  }
}

TEST(Governor, RandomScenariosUnderOverload) {
  std::mt19937 g(15);
  int arcs = 0, multiPart = 0;
  for (int i = 0; i < 12; ++i) {
    const PlantType plant = i % 2 ? PlantType::Ideal : PlantType::Model;
    const ParamSet p = randomScenario(g, plant);
    int motions = 0;
    for (const SegmentSpec& sp : p.scenario.segments) {
      arcs += sp.type == SegmentType::Arc;
      motions += sp.type != SegmentType::Rest;
    }
    multiPart += motions > 1;
    std::ostringstream what;
    what << "random scenario " << i << " (" << p.scenario.segments.size() << " segments, "
         << name(plant) << ", " << std::setprecision(3) << p.scenario.speed_factor
         << "x): " << toJson(p)["scenario"].dump();
    expectBounds(p, what.str());
  }
  EXPECT_GE(arcs, 3) << "the draw must hold arcs";
  EXPECT_GE(multiPart, 3) << "the draw must hold multi-part scenarios";
}

TEST(Governor, OvershootMetricOnHandMadeRows) {
  // A line from (0, 0.3) to (0.1, 0.3), then a rest: E passes the end by 2 mm after the
  // reference's middle; the points before the middle (even far "beyond" sideways) do not count.
  const Trajectory traj =
      Trajectory::build(Vec2(0.0, 0.3), {testing::line(Vec2(0.1, 0.3), 10.0), testing::rest(0.2)});
  MetricsAccumulator acc(traj, 1e-4);
  const auto row = [](double t, double xref, double x, int seg) {
    Trace::Row r{};
    r[kT] = t;
    r[kXref] = xref;
    r[kYref] = 0.3;
    r[kX] = x;
    r[kY] = 0.3;
    r[kUmaxX] = r[kUmaxY] = 25;
    r[kSegment] = seg;
    r[kPart] = 0;
    return r;
  };
  acc.add(row(0.0, 0.00, 0.0, 0));
  acc.add(row(0.1, 0.04, 0.03, 0));
  acc.add(row(0.2, 0.07, 0.06, 0));
  acc.add(row(0.3, 0.10, 0.102, 1));
  acc.add(row(0.4, 0.10, 0.1005, 1));
  const Metrics m = acc.result();
  EXPECT_NEAR(m.overshoot, 0.002, 1e-12);
  EXPECT_NEAR(m.parts[0].overshoot, 0.002, 1e-12);
  EXPECT_NEAR(toJson(m)["overshoot"].get<double>(), 0.002, 1e-12);
  EXPECT_NE(std::find(metricNames().begin(), metricNames().end(), "overshoot"),
            metricNames().end());
  // No overshoot: E stops short of the end.
  MetricsAccumulator short_(traj, 1e-4);
  short_.add(row(0.0, 0.00, 0.0, 0));
  short_.add(row(0.3, 0.10, 0.099, 1));
  EXPECT_EQ(short_.result().overshoot, 0.0);
}

TEST(Governor, ParameterSection) {
  const nlohmann::json def = toJson(ParamSet{});
  EXPECT_FALSE(def.contains("governor")) << "a set without the governor keeps today's text";
  ParamSet p;
  p.governor.enabled = true;
  p.governor.method = GovernorMethod::Online;
  p.governor.reserve = 0.3;
  const nlohmann::json j = toJson(p);
  ASSERT_TRUE(j.contains("governor"));
  EXPECT_EQ(j["governor"]["method"], "online");
  EXPECT_EQ(paramsFromJson(j).governor, p.governor);
  EXPECT_NE(paramsHash(p), paramsHash(ParamSet{}));
  nlohmann::json bad = j;
  bad["governor"]["reserve"] = 0.95;
  try {
    paramsFromJson(bad);
    ADD_FAILURE() << "reserve 0.95 accepted";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("governor.reserve"), std::string::npos) << e.what();
  }
  bad = j;
  bad["governor"]["sdot_min"] = 0;
  EXPECT_THROW(paramsFromJson(bad), ParamError);
  bad = j;
  bad["governor"]["method"] = "fast";
  EXPECT_THROW(paramsFromJson(bad), ParamError);
}

// ---- the measurement table of docs/governor.md (FIVEBAR_GOVERNOR_TABLE=<dir>) ----

std::string mm(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(v < 0.01 ? 4 : 2) << v * 1e3;
  return s.str();
}
std::string sec(double v) {
  if (!std::isfinite(v)) return "never";
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << v;
  return s.str();
}
std::string cells(const Metrics& m) {
  if (m.diverged) {
    std::ostringstream s;
    s << "diverges at " << std::fixed << std::setprecision(3) << m.t_diverged << " s | | |";
    return s.str();
  }
  return mm(m.d_max) + " | " + mm(m.d_lat_max) + " | " + mm(m.overshoot) + " | " +
         sec(m.cycle_time);
}

/// The largest speed factor at which the run without the governor never saturates (t_sat = 0),
/// by bisection (the uniform slow-down a user would pick by hand).
double uniformSpeed(ParamSet p) {
  double lo = 0.05, hi = 1.0;
  p.scenario.speed_factor = hi;
  if (simulate(p, {}, {}, true, RunOptions{false, {}}).metrics.t_sat == 0) return hi;
  for (int it = 0; it < 30; ++it) {
    const double m = 0.5 * (lo + hi);
    p.scenario.speed_factor = m;
    (simulate(p, {}, {}, true, RunOptions{false, {}}).metrics.t_sat == 0 ? lo : hi) = m;
  }
  return lo;
}

/// The time-optimal traversal under the u_max box up to the end of the last motion (the rests
/// before it at their nominal duration).
double timeOptimalBound(const ParamSet& p) {
  const Trajectory traj = Trajectory::fromScenario(p.scenario);
  const SpeedProfile prof =
      feasibleSpeedProfile(traj, Vec2(p.saturation.u_max[0], p.saturation.u_max[1]),
                           std::numeric_limits<double>::infinity(), p.controller.Ts, 0, 1e4);
  const Trajectory::Segment& last = traj.partPath(traj.parts() - 1);
  SpeedProfile upto = prof;
  upto.z.resize(std::min(prof.z.size(),
                         static_cast<std::size_t>(std::ceil((last.t0 + last.T) / prof.h)) + 1));
  return upto.traversalTime();
}

TEST(Governor, MeasurementTable) {
  const char* dir = std::getenv("FIVEBAR_GOVERNOR_TABLE");
  if (!dir) GTEST_SKIP() << "FIVEBAR_GOVERNOR_TABLE=<dir> writes the table of docs/governor.md";
  std::ostringstream o;
  o << "| scenario | speed | d_max | lateral | overshoot | cycle | online: d_max | lateral | "
       "overshoot | cycle | lookahead: d_max | lateral | overshoot | cycle | uniform slow-down: "
       "factor | cycle | time-optimal bound |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (ScenarioKind s : {ScenarioKind::Paper, ScenarioKind::Severe, ScenarioKind::Diagonal}) {
    const ParamSet base = scenarioParams(s, AwMode::Awca, PlantType::Model);
    const double su = uniformSpeed(base);
    for (double speed : {1.0, 1.3, 1.6, 2.0, 3.0}) {
      ParamSet p = base;
      p.scenario.speed_factor = speed;
      const Metrics off = simulate(p, {}, {}, true, RunOptions{false, {}}).metrics;
      const Metrics on =
          simulate(governed(p, GovernorMethod::Online), {}, {}, true, RunOptions{false, {}})
              .metrics;
      const Metrics la =
          simulate(governed(p, GovernorMethod::Lookahead), {}, {}, true, RunOptions{false, {}})
              .metrics;
      ParamSet u = base;
      u.scenario.speed_factor = std::min(speed, su);
      const Metrics um = simulate(u, {}, {}, true, RunOptions{false, {}}).metrics;
      std::ostringstream f;
      f << std::setprecision(4) << std::min(speed, su);
      o << "| " << name(s) << " | " << speed << "x | " << cells(off) << " | " << cells(on) << " | "
        << cells(la) << " | " << f.str() << " | " << sec(um.cycle_time) << " | "
        << sec(timeOptimalBound(p)) << " |\n";
    }
  }
  // The Bullet plant with friction and a payload the controller does not know (the golden
  // runs' mismatch), lookahead.
  o << "\n| Bullet plant, mismatch | speed | d_max | lateral | overshoot | cycle | t_sat |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (ScenarioKind s : {ScenarioKind::Paper, ScenarioKind::Severe})
    for (double speed : {1.0, 1.3, 2.0, 3.0}) {
      ParamSet p = governed(scenarioParams(s, AwMode::Awca, PlantType::Bullet));
      p.plant.mismatch.payload = 0.1;
      p.plant.mismatch.viscous_active = 0.01;
      p.plant.mismatch.coulomb_active = 0.02;
      p.scenario.speed_factor = speed;
      const Metrics m = simulate(p, {}, {}, true, RunOptions{false, {}}).metrics;
      o << "| " << name(s) << " | " << speed << "x | " << cells(m) << " | " << sec(m.t_sat)
        << " |\n";
    }
  std::ofstream(std::string(dir) + "/governor_table.md") << o.str();
  for (GovernorMethod m : {GovernorMethod::Online, GovernorMethod::Lookahead}) {
    ParamSet p = governed(scenarioParams(ScenarioKind::Severe, AwMode::Awca, PlantType::Model), m);
    p.scenario.speed_factor = 2.0;
    std::ofstream(std::string(dir) + "/severe_2x_" + name(m) + ".csv") << simulate(p).trace.csv();
  }
  std::cout << o.str();
}

}  // namespace
}  // namespace fivebar
