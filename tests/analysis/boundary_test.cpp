// The harmonic-balance prediction (eq. 16) against simulation. The linear controller with
// saturation has, in the full view (position loop closed), one intersection of -L_v with -1/N
// near 150 rad/s and u^ ~ 5 u_max. It is unstable by the Loeb criterion: the locus crosses the
// negative real axis downwards, so as the amplitude grows (N falls, -1/N moves left) the loop
// linearized with N(u^) gets a pole pair in the right half plane, and as it shrinks the pair
// returns. An oscillation whose amplitude at the saturation stays below u^ dies out and the loop
// recovers; one that passes u^ keeps growing. This bounds the region of attraction.
//
// The paper's part 2 is run (mode saturated, plant ideal) at overloads around the boundary. The
// describing function describes the free oscillation of the loop, so the amplitude compared with
// u^ is the peak |u| once the reference has come to rest (the final rest segment: constant
// x_ref, no feed-forward, the loop autonomous). The peak over the whole run (metrics.u_max_abs)
// also contains the forced swing at the end of the overloaded acceleration, which is not an
// oscillation of the loop and reaches ~9 u_max in runs that recover; for it the prediction holds
// one way only: every run that diverges passes u^, every run that stays below u^ recovers.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "core/analysis/analysis.hpp"
#include "core/control/trajectory.hpp"
#include "core/sim/simulator.hpp"

namespace fa = fivebar::analysis;

namespace {

constexpr double kTEnd = 4.0;  // s; the paper scenario itself lasts ~1.3 s

struct SatRun {
  double factor = 0;
  double peak = 0;       ///< metrics.u_max_abs: the whole run
  double free_peak = 0;  ///< max |u_i| after the reference has come to rest
  double tail_peak = 0;  ///< max |u_i| over the last 0.25 s of the run
  bool diverged = false;
  /// Recovered: not diverged and at rest at the end. Near the boundary the free response can
  /// linger at the unstable limit cycle for seconds before it decides; the runs are long
  /// (simulation.t_end) so that each one has decided.
  bool recovered(double u_max) const { return !diverged && tail_peak < 0.1 * u_max; }
};

SatRun runSaturated(double factor) {
  fivebar::ParamSet p;
  p.scenario.builtin = fivebar::ScenarioKind::Paper;
  p.scenario.speed_factor = factor;  // multiplies the paper's 1.1x overload of part 2
  p.simulation.t_end = kTEnd;
  const fivebar::RunResult r =
      fivebar::simulate(p, fivebar::AwMode::Saturated, fivebar::PlantType::Ideal);
  const auto traj = fivebar::Trajectory::fromScenario(p.scenario);
  const auto& last = traj.segments().back();
  EXPECT_EQ(last.kind, fivebar::SegmentType::Rest);
  SatRun s{factor, r.metrics.u_max_abs, 0.0, 0.0, r.metrics.diverged};
  for (const auto& row : r.trace.rows) {
    const double u = std::max(std::abs(row[fivebar::kUx]), std::abs(row[fivebar::kUy]));
    if (row[fivebar::kT] >= last.t0) s.free_peak = std::max(s.free_peak, u);
    if (row[fivebar::kT] >= kTEnd - 0.25) s.tail_peak = std::max(s.tail_peak, u);
  }
  return s;
}

struct Prediction {
  double uhat = NAN, uhat_sampled = NAN, u_max = NAN;
};

Prediction predict() {
  fa::AnalysisOptions o;
  o.sampled = true;
  const fa::AnalysisResult a = fa::analyze(fivebar::ParamSet{}, o);
  Prediction pr;
  pr.u_max = a.u_max;
  for (const auto& v : a.verdicts)
    if (v.mode == fivebar::AwMode::Linear && v.view == "full" && v.intersections.size() == 1 &&
        !v.intersections[0].stable)
      (v.sampled ? pr.uhat_sampled : pr.uhat) = v.intersections[0].uhat_rel * a.u_max;
  return pr;
}

}  // namespace

TEST(HarmonicBalanceVsSimulation, UnstableLimitCycleSeparatesRecoveringFromDivergingRuns) {
  const Prediction pr = predict();
  ASSERT_TRUE(std::isfinite(pr.uhat));
  ASSERT_TRUE(std::isfinite(pr.uhat_sampled));
  const double uhat = pr.uhat, um = pr.u_max;  // the continuous prediction, 5.22 u_max
  const auto show = [&](const SatRun& r) {
    std::cout << "  overload " << 1.1 * r.factor << "x: peak |u| " << r.peak / um
              << " u_max, after the reference "
              << "rests " << r.free_peak / um << " u_max: "
              << (r.diverged        ? "diverged"
                  : r.recovered(um) ? "recovered"
                                    : "undecided")
              << "\n";
  };
  // Sweep 1.023x .. 1.1x overload (factor 0.93 .. 1.0 of the paper's 1.1x).
  std::vector<SatRun> runs;
  for (int i = 0; i <= 14; ++i) runs.push_back(runSaturated(0.93 + 0.005 * i));
  int recovered = 0, diverged = 0;
  for (const SatRun& r : runs) {
    show(r);
    ASSERT_TRUE(r.diverged || r.recovered(um)) << "factor " << r.factor << " undecided at t_end";
    (r.diverged ? diverged : recovered) += 1;
    // the free oscillation: the prediction separates the outcomes
    if (r.diverged) {
      EXPECT_GT(r.free_peak, uhat) << "factor " << r.factor << " diverged below the predicted u^";
      EXPECT_GT(r.peak, uhat) << "factor " << r.factor;
    } else {
      EXPECT_LT(r.free_peak, uhat) << "factor " << r.factor << " recovered above the predicted u^";
    }
    // the whole run's peak: below u^ means recovery
    if (r.peak < uhat) {
      EXPECT_TRUE(r.recovered(um)) << "factor " << r.factor;
    }
  }
  // The boundary lies inside the sweep (the design note: between about 1.02x and 1.1x), and
  // the outcomes are ordered: below it every run recovers, above it every run diverges.
  EXPECT_GT(recovered, 0);
  EXPECT_GT(diverged, 0);
  for (size_t i = 1; i < runs.size(); ++i)
    if (runs[i - 1].diverged) {
      EXPECT_TRUE(runs[i].diverged) << "factor " << runs[i].factor;
    }

  // Locate the boundary by bisection and check the two runs that straddle it.
  double lo = 0, hi = 0;
  for (size_t i = 1; i < runs.size(); ++i)
    if (!runs[i - 1].diverged && runs[i].diverged) {
      lo = runs[i - 1].factor;
      hi = runs[i].factor;
    }
  ASSERT_LT(lo, hi);
  SatRun rlo = runSaturated(lo), rhi = runSaturated(hi);
  for (int i = 0; i < 6; ++i) {
    const SatRun m = runSaturated(0.5 * (lo + hi));
    show(m);
    ASSERT_TRUE(m.diverged || m.recovered(um)) << "factor " << m.factor << " undecided at t_end";
    (m.diverged ? hi : lo) = m.factor;
    (m.diverged ? rhi : rlo) = m;
  }
  std::cout << "  boundary between overload " << 1.1 * lo << "x (recovers; free peak "
            << rlo.free_peak / um << " u_max, whole-run peak " << rlo.peak / um << " u_max) and "
            << 1.1 * hi << "x (diverges; free "
            << "peak " << rhi.free_peak / um << " u_max); predicted u^ = " << uhat / um
            << " u_max (sampled loop: " << pr.uhat_sampled / um << " u_max)\n";
  EXPECT_TRUE(rlo.recovered(um));
  EXPECT_TRUE(rhi.diverged);
  EXPECT_GT(1.1 * lo, 1.02);
  EXPECT_LT(1.1 * hi, 1.10);
  EXPECT_GT(rhi.free_peak, uhat);
  // At the boundary the free response lingers near the unstable limit cycle: its amplitude is
  // the predicted one within the describing function's accuracy (the first harmonic only; both
  // the continuous and the sampled loop's prediction, 5%). Measured: the last recovering run's
  // free peak is 5.28 u_max against 5.22 (continuous) and 5.05 (sampled) predicted, so
  // exactly at the boundary the 1% error of the approximation decides, not the prediction.
  EXPECT_NEAR(rlo.free_peak / uhat, 1.0, 0.05);
  EXPECT_NEAR(rlo.free_peak / pr.uhat_sampled, 1.0, 0.05);
}
