// The benchmarks of section V on hand-made traces with known answers: a path offset laterally by
// a constant h along a line of length L has d = d_lat = h and Delta_A = h L, a wedge opening
// to H over L has Delta_A = H L / 2; on an arc of radius
// R offset radially by h over the angle phi, Delta_A = h (R + h) phi (the integrand uses the
// actual velocity along the tangent); overshoot along the line is distortion d but not lateral;
// the cycle time is the first sample from which the end effector stays within the tolerance.
// A diverged run reports diverged with the time, and its JSON holds no numbers.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <string>

#include "control_test_util.hpp"
#include "core/sim/metrics.hpp"

namespace fivebar {
namespace {

constexpr double kTs = 1e-3;
constexpr double kTol = 1e-4;  // settle tolerance (m)

Trace::Row row(double t, const Vec2& x, const Vec2& xd, int part) {
  Trace::Row r{};
  r[kT] = t;
  r[kX] = x.x();
  r[kY] = x.y();
  r[kVx] = xd.x();
  r[kVy] = xd.y();
  r[kVxRef] = xd.x();
  r[kVyRef] = xd.y();
  r[kUmaxX] = r[kUmaxY] = 25.0;
  r[kK] = -1;
  r[kPart] = part;
  return r;
}

/// Speeds 0, V, ..., V, 0 over n + 1 samples and the trapezoidal arc length they cover, so that
/// the positions and velocities of the hand-made trace are consistent: s_n = L at the end.
struct Profile {
  std::vector<double> v, s;
};
Profile trapezoidProfile(int n, double L) {
  const double V = L / ((n - 1) * kTs);
  Profile p;
  p.v.assign(n + 1, V);
  p.v.front() = p.v.back() = 0;
  p.s.assign(n + 1, 0.0);
  for (int i = 1; i <= n; ++i) p.s[i] = p.s[i - 1] + 0.5 * (p.v[i - 1] + p.v[i]) * kTs;
  return p;
}

const Vec2 kP0(0.0, 0.30);
const Vec2 kDir = Vec2(0.8, 0.6);
const Vec2 kNormal = Vec2(-0.6, 0.8);
constexpr double kL = 0.1;  // line length (m)

Trajectory lineTrajectory() {
  return Trajectory::build(kP0, {testing::line(kP0 + kL * kDir, 0, 0.1), testing::rest(0.2)});
}

TEST(Metrics, LateralOffsetAlongALine) {
  const Trajectory traj = lineTrajectory();
  const double h = 1e-3;
  const int n = 100;
  const Profile pr = trapezoidProfile(n, kL);
  ASSERT_NEAR(pr.s.back(), kL, 1e-15);
  Trace tr;
  for (int i = 0; i <= n; ++i)
    tr.rows.push_back(row(i * kTs, kP0 + pr.s[i] * kDir + h * kNormal, pr.v[i] * kDir, 0));
  // Back onto the end point, and rest there.
  for (int i = n + 1; i <= n + 60; ++i)
    tr.rows.push_back(row(i * kTs, kP0 + kL * kDir, Vec2::Zero(), 0));
  // 20 saturated samples: u_x = 30 against the bound 25, v_x = 25.
  for (int i = 10; i < 30; ++i) {
    tr.rows[i][kUx] = 30;
    tr.rows[i][kVxSat] = 25;
  }
  // One sample with a velocity error of (0.3, 0.4) m/s.
  tr.rows[50][kVxRef] += 0.3;
  tr.rows[50][kVyRef] += 0.4;
  const Metrics m = computeMetrics(tr, traj, kTol);
  EXPECT_NEAR(m.d_max, h, 1e-12);
  EXPECT_NEAR(m.d_lat_max, h, 1e-12);
  EXPECT_NEAR(m.area, h * kL, 1e-12 * h * kL);
  ASSERT_EQ(m.parts.size(), 1u);
  EXPECT_NEAR(m.parts[0].area, h * kL, 1e-12 * h * kL);
  EXPECT_NEAR(m.cycle_time, (n + 1) * kTs, 1e-12);
  EXPECT_NEAR(m.parts[0].settle_time, (n + 1) * kTs, 1e-12);
  EXPECT_NEAR(m.t_sat, 20 * kTs, 1e-12);
  EXPECT_NEAR(m.delta_max, 5.0, 1e-12);
  EXPECT_NEAR(m.u_max_abs, 30.0, 1e-12);
  EXPECT_NEAR(m.dxd_max, 0.5, 1e-12);
  EXPECT_FALSE(m.diverged);
  // The JSON carries the numbers.
  const nlohmann::json j = toJson(m);
  EXPECT_FALSE(j.at("diverged").get<bool>());
  EXPECT_NEAR(j.at("area").get<double>(), h * kL, 1e-15);
  EXPECT_NEAR(j.at("cycle_time").get<double>(), (n + 1) * kTs, 1e-12);
}

TEST(Metrics, OffsetScalesAreaAndDistance) {
  // Twice the offset, twice d and Delta_A; the other side of the line gives the same (|.|).
  const Trajectory traj = lineTrajectory();
  const int n = 80;
  const Profile pr = trapezoidProfile(n, kL);
  for (double h : {-2e-3, 4e-3}) {
    Trace tr;
    for (int i = 0; i <= n; ++i)
      tr.rows.push_back(row(i * kTs, kP0 + pr.s[i] * kDir + h * kNormal, pr.v[i] * kDir, 0));
    const Metrics m = computeMetrics(tr, traj, kTol);
    EXPECT_NEAR(m.d_max, std::abs(h), 1e-12);
    EXPECT_NEAR(m.area, std::abs(h) * kL, 1e-12 * std::abs(h) * kL);
    // The end point is never reached within the tolerance: no cycle time (JSON null).
    EXPECT_TRUE(std::isnan(m.cycle_time));
    EXPECT_TRUE(toJson(m).at("cycle_time").is_null());
  }
}

TEST(Metrics, RowsWithGapsIntegrateOverTheirOwnSpacing) {
  // A telemetry trace with lost rows (and a changed decimation) still gives the triangle and
  // the time in saturation: the quadrature uses each row's own spacing.
  const Trajectory traj = lineTrajectory();
  const double H = 2e-3;
  const int n = 60;
  const double V = kL / (n * kTs);
  Trace tr;
  for (int i = 0; i <= n; ++i) {
    if ((i > 10 && i < 17) || (i > 30 && i % 4 != 0)) continue;  // a gap, then every 4th row
    const double s = kL * i / n;
    tr.rows.push_back(row(i * kTs, kP0 + s * kDir + (H * s / kL) * kNormal,
                          V * kDir + (H * V / kL) * kNormal, 0));
    if (i >= 20 && i < 40) tr.rows.back()[kUx] = 30;  // saturated over [20, 40) Ts
  }
  const Metrics m = computeMetrics(tr, traj, kTol);
  EXPECT_NEAR(m.area, 0.5 * H * kL, 1e-12 * H * kL);
  EXPECT_NEAR(m.t_sat, 20 * kTs, 1e-12);
}

TEST(Metrics, WedgeAreaIsTheTriangle) {
  // The offset grows linearly from 0 to H along the line at constant speed: Delta_A is the
  // triangle H L / 2 (the integrand is linear in time: the quadrature must be exact for it).
  const Trajectory traj = lineTrajectory();
  const double H = 2e-3;
  const int n = 50;
  const double V = kL / (n * kTs);
  Trace tr;
  for (int i = 0; i <= n; ++i) {
    const double s = kL * i / n;
    tr.rows.push_back(row(i * kTs, kP0 + s * kDir + (H * s / kL) * kNormal,
                          V * kDir + (H * V / kL) * kNormal, 0));
  }
  const Metrics m = computeMetrics(tr, traj, kTol);
  EXPECT_NEAR(m.area, 0.5 * H * kL, 1e-12 * H * kL);
  EXPECT_NEAR(m.d_max, H, 1e-12);
  EXPECT_NEAR(m.d_lat_max, H, 1e-12);
}

TEST(Metrics, OvershootAlongTheLineIsDistortionButNotLateral) {
  const Trajectory traj = lineTrajectory();
  const double over = 3e-3;
  Trace tr;
  for (int i = 0; i <= 40; ++i) {
    const double s =
        kL + over * std::sin(std::numbers::pi * i / 40.0);  // out beyond the end and back
    tr.rows.push_back(row(i * kTs, kP0 + s * kDir, Vec2::Zero(), 0));
  }
  const Metrics m = computeMetrics(tr, traj, kTol);
  EXPECT_NEAR(m.d_max, over, 1e-12);
  EXPECT_LT(m.d_lat_max, 1e-15);
  EXPECT_LT(m.area, 1e-18);
}

TEST(Metrics, RadialOffsetOnAnArc) {
  const Vec2 c(0.0, 0.30);
  const double R = 0.08, th0 = -0.3, phi = 1.2, h = 5e-4;
  const Vec2 start = c + R * Vec2(std::cos(th0), std::sin(th0));
  const Trajectory traj =
      Trajectory::build(start, {testing::arc(c, phi, 0, 0.2), testing::rest(0.1)});
  const int n = 200;
  Trace tr;
  // Angular positions by the same trapezoid as the speeds, so that the trace is consistent.
  const Profile pr = trapezoidProfile(n, phi);
  for (int i = 0; i <= n; ++i) {
    const double th = th0 + pr.s[i];
    const Vec2 radial(std::cos(th), std::sin(th)), tang(-std::sin(th), std::cos(th));
    tr.rows.push_back(row(i * kTs, c + (R + h) * radial, (R + h) * pr.v[i] * tang, 0));
  }
  const Metrics m = computeMetrics(tr, traj, kTol);
  EXPECT_NEAR(m.d_max, h, 1e-12);
  EXPECT_NEAR(m.d_lat_max, h, 1e-12);
  EXPECT_NEAR(m.area, h * (R + h) * phi, 1e-9 * h * (R + h) * phi);
}

TEST(Metrics, AreasArePerPartAndNotBridged) {
  // Two parts: the line, then back along a perpendicular line, each offset by its own h; the
  // second part starts with a nonzero integrand (a bridge across the part change would add
  // half a sample of it).
  const Vec2 p1 = kP0 + kL * kDir, p2 = p1 + 0.05 * kNormal;
  const Trajectory traj = Trajectory::build(kP0, {testing::line(p1, 0, 0.1), testing::rest(0.05),
                                                  testing::line(p2, 0, 0.1), testing::rest(0.05)});
  ASSERT_EQ(traj.parts(), 2);
  const double h0 = 1e-3, h1 = 2e-3;
  const int n = 100;
  const Profile pr = trapezoidProfile(n, kL);
  Trace tr;
  int i = 0;
  for (; i <= n; ++i)
    tr.rows.push_back(row(i * kTs, kP0 + pr.s[i] * kDir + h0 * kNormal, pr.v[i] * kDir, 0));
  const double V = 0.05 / (40 * kTs);  // constant speed, 41 samples: covers 0.05 m by trapezoid
  for (int j = 0; j <= 40; ++j, ++i)
    tr.rows.push_back(row(i * kTs, p1 + (j * V * kTs) * kNormal + h1 * kDir, V * kNormal, 1));
  const Metrics m = computeMetrics(tr, traj, kTol);
  ASSERT_EQ(m.parts.size(), 2u);
  EXPECT_NEAR(m.parts[0].area, h0 * kL, 1e-12 * h0 * kL);
  EXPECT_NEAR(m.parts[1].area, h1 * 0.05, 1e-12 * h1 * 0.05);
  EXPECT_NEAR(m.area, h0 * kL + h1 * 0.05, 1e-12);
  EXPECT_NEAR(m.parts[0].d_lat_max, h0, 1e-12);
  EXPECT_NEAR(m.parts[1].d_lat_max, h1, 1e-12);
  EXPECT_NEAR(m.d_lat_max, h1, 1e-12);
}

TEST(Metrics, DivergedRunReportsTheTimeAndNoNumbers) {
  // The saturated linear controller on the paper scenario diverges (design notes).
  ParamSet p = testing::scenarioParams(ScenarioKind::Paper, AwMode::Saturated, PlantType::Ideal);
  Simulation sim(p);
  sim.run();
  ASSERT_TRUE(sim.diverged());
  const Metrics m = sim.metrics();
  EXPECT_TRUE(m.diverged);
  ASSERT_TRUE(std::isfinite(m.t_diverged));
  // The run stopped there: the last row is within one sample of the reported time.
  ASSERT_FALSE(sim.trace().rows.empty());
  EXPECT_NEAR(sim.trace().rows.back()[kT], m.t_diverged, p.controller.Ts + 1e-12);
  EXPECT_LT(m.t_diverged, sim.endTime());
  EXPECT_NE(m.reason.find("diverged at t ="), std::string::npos) << m.reason;
  const nlohmann::json j = toJson(m);
  std::set<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.insert(it.key());
  EXPECT_EQ(keys, (std::set<std::string>{"diverged", "t_diverged", "reason"}));
  EXPECT_TRUE(j.at("diverged").get<bool>());
  EXPECT_DOUBLE_EQ(j.at("t_diverged").get<double>(), m.t_diverged);
  EXPECT_EQ(j.at("reason").get<std::string>(), m.reason);
  // A tighter divergence bound stops it earlier, with the position-error reason.
  p.simulation.diverge_error = 0.01;
  Simulation tight(p);
  tight.run();
  ASSERT_TRUE(tight.diverged());
  EXPECT_LT(tight.metrics().t_diverged, m.t_diverged);
  EXPECT_NE(tight.divergeReason().find("simulation.diverge_error"), std::string::npos)
      << tight.divergeReason();
}

TEST(Metrics, SimulationTraceDistanceIsTheMetricDistance) {
  // The trace's d column is eq. (23) against the current part's path, the same as the metric.
  const ParamSet p = testing::scenarioParams(ScenarioKind::Paper, AwMode::Awcs, PlantType::Ideal);
  const RunResult r = simulate(p);
  const Trajectory traj = Trajectory::fromScenario(p.scenario);
  double dmax = 0;
  for (const auto& rw : r.trace.rows) {
    const PathProjection pp = traj.project(static_cast<int>(rw[kPart]), Vec2(rw[kX], rw[kY]));
    EXPECT_NEAR(rw[kD], pp.dist, 1e-15);
    EXPECT_NEAR(rw[kDLat], pp.dist_extended, 1e-15);
    dmax = std::max(dmax, rw[kD]);
  }
  EXPECT_DOUBLE_EQ(r.metrics.d_max, dmax);
}

}  // namespace
}  // namespace fivebar
