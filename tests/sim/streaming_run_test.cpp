// A run's memory is bounded (issue #13): the metrics accumulate sample by sample, the rows go
// to a sink as they are produced, and the whole trace is kept only on request. These tests hold
// the streaming metrics to the post-hoc computation the code had before (kept here as an
// independent reference: one pass over the whole trace, looking forward and back), bit for
// bit, on every built-in scenario with every mode on the ideal and model plants, on diverged
// runs and on hand-made traces with gaps; a run that keeps no trace gives the same metrics and
// hands the same rows to its sink; a run longer than the sample-count limit is refused before
// it starts, naming controller.Ts and simulation.t_end.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"
#include "core/params/schema.hpp"
#include "core/sim/metrics.hpp"
#include "core/sim/simulator.hpp"

namespace fivebar {
namespace {

/// The metrics as the code computed them before they were streamed: after the run, over the
/// whole trace (dtFwd from the next row, Ts from the first two).
Metrics referenceMetrics(const Trace& tr, const Trajectory& traj, double tol) {
  Metrics m;
  m.parts.resize(traj.parts());
  if (tr.rows.empty()) return m;
  const double Ts = tr.rows.size() > 1 ? tr.rows[1][kT] - tr.rows[0][kT] : 0.0;
  const Vec2 finalPoint = traj.segments().back().p1;
  double lastOutside = -1;
  std::vector<double> partLastOutside(traj.parts(), -1.0);
  std::vector<double> partAreaSigned(traj.parts(), 0.0);
  double prevIntegrand = 0;
  int prevPart = -1;
  for (size_t n = 0; n < tr.rows.size(); ++n) {
    const Trace::Row& r = tr.rows[n];
    const int part = static_cast<int>(r[kPart]);
    const Vec2 x(r[kX], r[kY]), xd(r[kVx], r[kVy]);
    const PathProjection pp = traj.project(part, x);
    PartMetrics& pm = m.parts[part];
    pm.d_max = std::max(pm.d_max, pp.dist);
    pm.d_lat_max = std::max(pm.d_lat_max, pp.dist_extended);
    const double integrand = pp.dist_extended * std::abs(xd.dot(pp.tangent));
    const double dtBack = n > 0 ? r[kT] - tr.rows[n - 1][kT] : Ts;
    const double dtFwd = n + 1 < tr.rows.size() ? tr.rows[n + 1][kT] - r[kT] : Ts;
    if (part == prevPart) partAreaSigned[part] += 0.5 * (integrand + prevIntegrand) * dtBack;
    prevIntegrand = integrand;
    prevPart = part;
    m.dxd_max = std::max(m.dxd_max, std::hypot(r[kVxRef] - r[kVx], r[kVyRef] - r[kVy]));
    m.delta_max = std::max(m.delta_max, std::hypot(r[kVxSat] - r[kUx], r[kVySat] - r[kUy]));
    m.u_max_abs = std::max({m.u_max_abs, std::abs(r[kUx]), std::abs(r[kUy])});
    if (std::abs(r[kUx]) > r[kUmaxX] || std::abs(r[kUy]) > r[kUmaxY]) m.t_sat += dtFwd;
    if ((x - finalPoint).norm() > tol) lastOutside = r[kT];
    if ((x - traj.partPath(part).p1).norm() > tol) partLastOutside[part] = r[kT];
  }
  for (int p = 0; p < traj.parts(); ++p) {
    PartMetrics& pm = m.parts[p];
    pm.area = std::abs(partAreaSigned[p]);
    m.d_max = std::max(m.d_max, pm.d_max);
    m.d_lat_max = std::max(m.d_lat_max, pm.d_lat_max);
    m.area += pm.area;
    const double partEnd = p + 1 < traj.parts() ? traj.partStart(p + 1) : tr.rows.back()[kT];
    if (partLastOutside[p] + Ts < partEnd - 0.5 * Ts)
      pm.settle_time = partLastOutside[p] + Ts - traj.partStart(p);
  }
  const double tEnd = tr.rows.back()[kT];
  if (lastOutside + Ts < tEnd - 0.5 * Ts) m.cycle_time = lastOutside + Ts;
  return m;
}

bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/// Every number of the metrics, bit for bit (NaN "not reached" included).
void expectSameMetrics(const Metrics& a, const Metrics& b, const std::string& what) {
  const std::vector<std::pair<const char*, std::pair<double, double>>> fields{
      {"d_max", {a.d_max, b.d_max}},
      {"area", {a.area, b.area}},
      {"d_lat_max", {a.d_lat_max, b.d_lat_max}},
      {"dxd_max", {a.dxd_max, b.dxd_max}},
      {"delta_max", {a.delta_max, b.delta_max}},
      {"u_max_abs", {a.u_max_abs, b.u_max_abs}},
      {"cycle_time", {a.cycle_time, b.cycle_time}},
      {"t_sat", {a.t_sat, b.t_sat}}};
  for (const auto& [n, v] : fields)
    EXPECT_TRUE(sameBits(v.first, v.second))
        << what << ": " << n << " " << v.first << " vs " << v.second;
  ASSERT_EQ(a.parts.size(), b.parts.size()) << what;
  for (size_t p = 0; p < a.parts.size(); ++p) {
    EXPECT_TRUE(sameBits(a.parts[p].d_max, b.parts[p].d_max)) << what << " part " << p;
    EXPECT_TRUE(sameBits(a.parts[p].area, b.parts[p].area)) << what << " part " << p;
    EXPECT_TRUE(sameBits(a.parts[p].d_lat_max, b.parts[p].d_lat_max)) << what << " part " << p;
    EXPECT_TRUE(sameBits(a.parts[p].settle_time, b.parts[p].settle_time))
        << what << " part " << p << ": settle_time " << a.parts[p].settle_time << " vs "
        << b.parts[p].settle_time;
  }
  EXPECT_EQ(a.diverged, b.diverged) << what;
  EXPECT_TRUE(sameBits(a.t_diverged, b.t_diverged)) << what;
  EXPECT_EQ(a.reason, b.reason) << what;
}

std::vector<std::pair<std::string, ParamSet>> builtinRuns() {
  std::vector<std::pair<std::string, ParamSet>> runs;
  const std::string arc = std::string(FIVEBAR_SOURCE_DIR) + "/resources/scenarios/arc-demo.json";
  for (PlantType plant : {PlantType::Ideal, PlantType::Model})
    for (int s = 0; s < 4; ++s)
      for (AwMode mode : {AwMode::Linear, AwMode::Saturated, AwMode::Awcs, AwMode::Awca,
                          AwMode::Clamping, AwMode::Backcalc, AwMode::Vector}) {
        ParamSet p;
        p.plant.type = plant;
        p.anti_windup.mode = mode;
        if (s < 3) {
          p.scenario.builtin = static_cast<ScenarioKind>(s);
        } else {
          p.scenario.builtin = ScenarioKind::Custom;
          p.scenario.file = arc;
          p.scenario.speed_factor = 1.5;
          resolveScenarioFile(p);
        }
        runs.push_back({name(p.scenario.builtin) + "/" + name(mode) + "/" + name(plant), p});
      }
  return runs;
}

TEST(StreamingRun, MetricsEqualThePostHocComputationOnEveryBuiltinRun) {
  int diverged = 0, settled = 0;
  for (const auto& [what, p] : builtinRuns()) {
    Simulation sim(p);
    sim.run();
    ASSERT_EQ(static_cast<long>(sim.trace().size()), sim.samples()) << what;
    const Metrics streamed = sim.metrics();
    const Metrics posthoc =
        referenceMetrics(sim.trace(), sim.trajectory(), p.simulation.settle_tolerance);
    if (sim.diverged()) {
      ++diverged;
      // The simulation adds the divergence; the numbers underneath still agree.
      EXPECT_TRUE(streamed.diverged) << what;
      Metrics s = streamed;
      s.diverged = false;
      s.t_diverged = std::numeric_limits<double>::quiet_NaN();
      s.reason.clear();
      expectSameMetrics(s, posthoc, what);
    } else {
      if (std::isfinite(streamed.cycle_time)) ++settled;
      expectSameMetrics(streamed, posthoc, what);
    }
    // computeMetrics over a stored trace is the same accumulator: the same numbers.
    expectSameMetrics(computeMetrics(sim.trace(), sim.trajectory(), p.simulation.settle_tolerance),
                      posthoc, what + " (computeMetrics)");
  }
  // The set covers both endings and settling (else the comparison would miss branches).
  EXPECT_GT(diverged, 0);
  EXPECT_GT(settled, 0);
}

TEST(StreamingRun, MetricsEqualThePostHocComputationOnTracesWithGaps) {
  // A telemetry trace: rows lost at random (uneven spacing), saturated stretches, parts.
  ParamSet p;
  p.scenario.builtin = ScenarioKind::Severe;
  p.anti_windup.mode = AwMode::Awca;
  const RunResult r = simulate(p);
  const Trajectory traj = Trajectory::fromScenario(p.scenario);
  std::mt19937 rng(3);
  std::bernoulli_distribution keep(0.7);
  for (int trial = 0; trial < 5; ++trial) {
    Trace gappy;
    for (const auto& row : r.trace.rows)
      if (keep(rng)) gappy.rows.push_back(row);
    expectSameMetrics(computeMetrics(gappy, traj, p.simulation.settle_tolerance),
                      referenceMetrics(gappy, traj, p.simulation.settle_tolerance),
                      "gappy trace " + std::to_string(trial));
  }
  // One row, and none.
  Trace one;
  one.rows.push_back(r.trace.rows.at(r.trace.size() / 2));
  expectSameMetrics(computeMetrics(one, traj, 1e-4), referenceMetrics(one, traj, 1e-4), "one row");
  expectSameMetrics(computeMetrics(Trace{}, traj, 1e-4), referenceMetrics(Trace{}, traj, 1e-4),
                    "no rows");
}

TEST(StreamingRun, ARunWithoutTraceGivesTheSameMetricsAndRowsToItsSink) {
  for (AwMode mode : {AwMode::Awca, AwMode::Saturated}) {  // one settles, one diverges
    ParamSet p;
    p.scenario.builtin = ScenarioKind::Paper;
    p.anti_windup.mode = mode;
    p.plant.type = PlantType::Ideal;
    const RunResult kept = simulate(p);
    std::vector<Trace::Row> sunk;
    RunOptions o;
    o.keep_trace = false;
    o.row_sink = [&sunk](const Trace::Row& row) { sunk.push_back(row); };
    const RunResult bare = simulate(p, {}, {}, true, o);
    EXPECT_TRUE(bare.trace.rows.empty());
    EXPECT_EQ(bare.samples, kept.samples);
    EXPECT_EQ(static_cast<long>(kept.trace.size()), kept.samples);
    ASSERT_EQ(sunk.size(), kept.trace.size());
    EXPECT_EQ(std::memcmp(sunk.data(), kept.trace.rows.data(), sunk.size() * sizeof(Trace::Row)),
              0);
    expectSameMetrics(bare.metrics, kept.metrics, name(mode));
  }
  // compare's path: several modes without traces.
  ParamSet p;
  const auto runs = simulateModes(p, {AwMode::Awcs, AwMode::Awca}, PlantType::Ideal, 2, false);
  for (const RunResult& r : runs) {
    EXPECT_TRUE(r.trace.rows.empty());
    EXPECT_GT(r.samples, 0);
    expectSameMetrics(r.metrics, simulate(p, r.mode, PlantType::Ideal).metrics, name(r.mode));
  }
}

ParamError refusal(const ParamSet& p) {
  try {
    RunOptions o;
    o.keep_trace = false;
    Simulation sim(p, {}, {}, true, o);
  } catch (const ParamError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParamError";
  return ParamError("-", "-", "-");
}

TEST(StreamingRun, ARunBeyondTheSampleLimitIsRefusedBeforeItStarts) {
  ParamSet p;
  p.controller.Ts = 1e-6;
  p.simulation.t_end = 3600;  // 3.6e9 samples
  const ParamError e = refusal(p);
  EXPECT_EQ(e.field(), "simulation.t_end");
  const std::string what = e.what();
  EXPECT_NE(what.find("controller.Ts"), std::string::npos) << what;
  EXPECT_NE(what.find(numberText(kMaxRunSamples)), std::string::npos) << what;
  EXPECT_NE(what.find("3600"), std::string::npos) << what;
  EXPECT_NE(what.find("1e-06"), std::string::npos) << what;
  // t_end = 0: the scenario's duration counts, and the message says so.
  ParamSet q;
  q.controller.Ts = 1e-6;
  q.scenario.builtin = ScenarioKind::Custom;
  q.scenario.start = Vec2(0.1, 0.25);
  SegmentSpec l;
  l.type = SegmentType::Line;
  l.to = Vec2(0.0, 0.3);
  l.peak_accel = 5;
  SegmentSpec r;
  r.type = SegmentType::Rest;
  r.duration = 100;  // 1e8 samples
  q.scenario.segments = {l, r};
  const std::string w2 = refusal(q).what();
  EXPECT_NE(w2.find("scenario's"), std::string::npos) << w2;
  // An hour at 4 kHz (14.4 M samples) is allowed: building the run is accepted.
  ParamSet hour;
  hour.simulation.t_end = 3600;
  ASSERT_LE(hour.simulation.t_end / hour.controller.Ts, kMaxRunSamples);
  RunOptions o;
  o.keep_trace = false;
  EXPECT_NO_THROW(Simulation(hour, {}, {}, true, o));
  // The limit is the one the schema documents (docs/parameters.md's table comes from it).
  const FieldSpec* f = findFieldSpec("simulation.t_end");
  ASSERT_NE(f, nullptr);
  EXPECT_NE(f->extraBound.find(numberText(kMaxRunSamples)), std::string::npos) << f->extraBound;
  EXPECT_NE(f->extraBound.find("controller.Ts"), std::string::npos) << f->extraBound;
}

}  // namespace
}  // namespace fivebar
