// The paper's experiment (section V, Fig. 9-14) on the built-in `paper` scenario: part 2 is a
// diagonal (0.3, 0.15) m move whose dominant axis asks for 1.1x the saturation bound.
//  - awca keeps the velocity error xdot_ref - xdot along the reference direction while an
//    axis saturates (eq. 22, Fig. 13); awcs does not.
//  - `saturated` diverges (or distorts far more than every other mode); awcs leaves the path
//    sideways; awca's lateral distortion and Delta_A are at most 5 % of awcs's (Fig. 14).

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "control_test_util.hpp"

namespace fivebar {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

struct AngleStats {
  int samples = 0;
  double max_deg = 0;
  double mean_deg = 0;
};

/// Angle between the line of the velocity error and the reference direction (0 to 90 deg: the
/// error may point along or against xdot_ref, both keep the path) over part 2 while the run
/// saturates: for awca the samples with k >= 0 (the scheduled axis, trace column k), for the
/// others the samples with some |u_i| > u_max,i. Samples whose error is below minFraction of
/// the largest error in that window are left out (their direction is noise).
AngleStats velocityErrorAngle(const Trace& tr, bool useK, double minFraction) {
  std::vector<std::pair<Vec2, Vec2>> window;  // (xdot_ref, xdot_ref - xdot)
  double emax = 0;
  for (const auto& r : tr.rows) {
    if (static_cast<int>(r[kPart]) != 1) continue;
    const bool saturating =
        useK ? r[kK] >= 0 : (std::abs(r[kUx]) > r[kUmaxX] || std::abs(r[kUy]) > r[kUmaxY]);
    if (!saturating) continue;
    const Vec2 xdRef(r[kVxRef], r[kVyRef]), xd(r[kVx], r[kVy]);
    window.emplace_back(xdRef, xdRef - xd);
    emax = std::max(emax, (xdRef - xd).norm());
  }
  AngleStats s;
  double sum = 0;
  for (const auto& [ref, err] : window) {
    if (err.norm() < minFraction * emax) continue;
    double a = testing::angleBetween(err, ref);
    if (!std::isfinite(a)) continue;
    a = std::min(a, std::numbers::pi - a);
    ++s.samples;
    s.max_deg = std::max(s.max_deg, a * kDeg);
    sum += a * kDeg;
  }
  s.mean_deg = s.samples > 0 ? sum / s.samples : 0;
  return s;
}

TEST(PaperScenario, AwcaKeepsTheVelocityErrorAlongTheReference) {
  // Ideal plant (the linearized axes of eq. 10), every sample with k >= 0: awca's error stays on
  // the reference line to 1e-3 deg (measured ~1e-5 deg); awcs's leans off it by ~26.5 deg on
  // average (its error is nearly along x alone, the saturated axis: atan(0.15/0.3) = 26.6 deg).
  // Model plant: the nonlinear robot adds a small cross-coupling that dominates the direction
  // while the error is still tiny, so there the samples with at least 10 % of the largest
  // error count; bound 1 deg.
  for (const PlantType plant : {PlantType::Ideal, PlantType::Model}) {
    const ParamSet p = testing::scenarioParams(ScenarioKind::Paper, AwMode::Awca, plant);
    const RunResult awca = simulate(p, AwMode::Awca);
    const RunResult awcs = simulate(p, AwMode::Awcs);
    ASSERT_FALSE(awca.metrics.diverged) << awca.metrics.reason;
    ASSERT_FALSE(awcs.metrics.diverged) << awcs.metrics.reason;
    const double minFraction = plant == PlantType::Ideal ? 0.0 : 0.1;
    const AngleStats a = velocityErrorAngle(awca.trace, true, minFraction);
    const AngleStats s = velocityErrorAngle(awcs.trace, false, minFraction);
    std::cout << "[eq. 22, " << plant << "] awca: " << a.samples
              << " samples with k >= 0, angle max " << a.max_deg << " deg, mean " << a.mean_deg
              << " deg; awcs: " << s.samples << " saturated samples, angle max " << s.max_deg
              << " deg, mean " << s.mean_deg << " deg\n";
    ASSERT_GT(a.samples, 40);  // >= 10 ms of saturation in part 2
    ASSERT_GT(s.samples, 40);
    EXPECT_LT(a.max_deg, plant == PlantType::Ideal ? 1e-3 : 1.0) << plant;
    EXPECT_GT(s.mean_deg, 20.0) << plant;
    EXPECT_GT(s.max_deg, 25.0) << plant;
  }
}

struct ModeRuns {
  RunResult linear, saturated, awcs, awca;
};

ModeRuns runFourModes(PlantType plant) {
  const ParamSet p = testing::scenarioParams(ScenarioKind::Paper, AwMode::Awca, plant);
  const auto r =
      simulateModes(p, {AwMode::Linear, AwMode::Saturated, AwMode::Awcs, AwMode::Awca}, plant, 2);
  return {r[0], r[1], r[2], r[3]};
}

void expectFig14(PlantType plant) {
  const ModeRuns m = runFourModes(plant);
  ASSERT_FALSE(m.linear.metrics.diverged) << m.linear.metrics.reason;
  ASSERT_FALSE(m.awcs.metrics.diverged) << m.awcs.metrics.reason;
  ASSERT_FALSE(m.awca.metrics.diverged) << m.awca.metrics.reason;
  const Metrics &L = m.linear.metrics, &S = m.awcs.metrics, &A = m.awca.metrics,
                &X = m.saturated.metrics;
  std::cout << "[Fig. 14, " << plant << "] d_lat_max: linear " << L.d_lat_max * 1e3 << " mm, awcs "
            << S.d_lat_max * 1e3 << " mm, awca " << A.d_lat_max * 1e3 << " mm (awca/awcs "
            << A.d_lat_max / S.d_lat_max << "); area: awcs " << S.area * 1e6 << " mm^2, awca "
            << A.area * 1e6 << " mm^2 (awca/awcs " << A.area / S.area << "); saturated: "
            << (X.diverged ? X.reason : "d_max " + std::to_string(X.d_max * 1e3) + " mm") << "\n";
  // `saturated` diverges, or distorts far more (10x) than each of the others.
  if (!X.diverged) {
    for (const Metrics* o : {&L, &S, &A}) {
      EXPECT_GT(X.d_max, 10 * o->d_max);
      EXPECT_GT(X.area, 10 * o->area);
    }
  } else {
    EXPECT_TRUE(std::isfinite(X.t_diverged));
    // It diverges after part 2 has started, where the saturation acts.
    const Trajectory traj = Trajectory::fromScenario(
        testing::scenarioParams(ScenarioKind::Paper, AwMode::Awca, plant).scenario);
    EXPECT_GT(X.t_diverged, traj.partStart(1));
  }
  // awcs leaves the path sideways; awca keeps to it.
  EXPECT_GT(S.d_lat_max, 0.3e-3);
  EXPECT_LE(A.d_lat_max, 0.05 * S.d_lat_max);
  EXPECT_LE(A.area, 0.05 * S.area);
  // Both anti-windup modes pay with a larger velocity error than the linear controller.
  EXPECT_GT(A.dxd_max, 5 * L.dxd_max);
  EXPECT_GT(S.dxd_max, 5 * L.dxd_max);
  // The saturation really acts in both.
  EXPECT_GT(A.t_sat, 0.01);
  EXPECT_GT(S.t_sat, 0.01);
}

TEST(PaperScenario, Fig14OnIdealPlant) {
  expectFig14(PlantType::Ideal);
}
TEST(PaperScenario, Fig14OnModelPlant) {
  expectFig14(PlantType::Model);
}

}  // namespace
}  // namespace fivebar
