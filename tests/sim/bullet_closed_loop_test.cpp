// The Bullet plant in closed loop (issue 5): the anti-windup comparison survives a robot that the
// controller does not know exactly, and the mismatch settings act.
#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/simulator.hpp"

namespace fivebar {
namespace {

double maxTrackingError(const Trace& tr) {
  double e = 0;
  for (const auto& r : tr.rows) e = std::max(e, std::hypot(r[kX] - r[kXref], r[kY] - r[kYref]));
  return e;
}

TEST(BulletClosedLoop, PaperScenarioAgreesWithModelPlant) {
  const ParamSet p;  // defaults: the paper scenario
  const RunResult awcsModel = simulate(p, AwMode::Awcs, PlantType::Model);
  const RunResult awcsBullet = simulate(p, AwMode::Awcs, PlantType::Bullet);
  const RunResult awcaModel = simulate(p, AwMode::Awca, PlantType::Model);
  const RunResult awcaBullet = simulate(p, AwMode::Awca, PlantType::Bullet);
  for (const auto* r : {&awcsModel, &awcsBullet, &awcaModel, &awcaBullet})
    ASSERT_FALSE(r->metrics.diverged) << r->mode << " on " << r->plant << ": " << r->metrics.reason;
  // awcs: d_max and Delta_A within 10 % of the model plant's.
  EXPECT_NEAR(awcsBullet.metrics.d_max, awcsModel.metrics.d_max, 0.10 * awcsModel.metrics.d_max);
  EXPECT_NEAR(awcsBullet.metrics.area, awcsModel.metrics.area, 0.10 * awcsModel.metrics.area);
  // awca: d_max within 10 %, and its Delta_A (near zero) at most 5 % of awcs's.
  EXPECT_NEAR(awcaBullet.metrics.d_max, awcaModel.metrics.d_max, 0.10 * awcaModel.metrics.d_max);
  EXPECT_LE(awcaBullet.metrics.area, 0.05 * awcsBullet.metrics.area);
  EXPECT_LE(awcaBullet.metrics.d_lat_max, 0.05 * awcsBullet.metrics.d_lat_max);
  // The loop stays closed throughout.
  double gap = 0;
  for (const auto& r : awcaBullet.trace.rows) gap = std::max(gap, r[kLoopGap]);
  EXPECT_LT(gap, 1e-6);
  EXPECT_GT(gap, 0.0);  // measured, not a constant zero
}

TEST(BulletClosedLoop, FrictionIncreasesTrackingError) {
  ParamSet p;
  p.scenario.builtin = ScenarioKind::Mild;
  const double base = maxTrackingError(simulate(p, AwMode::Linear, PlantType::Bullet).trace);
  p.plant.mismatch.viscous_active = 0.05;
  p.plant.mismatch.coulomb_active = 0.5;
  p.plant.mismatch.viscous_passive = 0.01;
  p.plant.mismatch.coulomb_passive = 0.05;
  const RunResult fr = simulate(p, AwMode::Linear, PlantType::Bullet);
  ASSERT_FALSE(fr.metrics.diverged) << fr.metrics.reason;
  EXPECT_GT(maxTrackingError(fr.trace), 1.5 * base);  // the PI rejects most of it
}

TEST(BulletClosedLoop, PayloadMakesTheControllerModelWrong) {
  ParamSet p;
  p.scenario.builtin = ScenarioKind::Mild;
  const RunResult nominal = simulate(p, AwMode::Linear, PlantType::Bullet);
  p.plant.mismatch.payload = 0.5;
  const RunResult heavy = simulate(p, AwMode::Linear, PlantType::Bullet);
  const RunResult heavyModel = simulate(p, AwMode::Linear, PlantType::Model);
  ASSERT_FALSE(heavy.metrics.diverged) << heavy.metrics.reason;
  // The linearization of eq. (9) uses the nominal M^: the loop no longer sees double
  // integrators and the error grows; the analytic plant with the same payload agrees.
  EXPECT_GT(maxTrackingError(heavy.trace), 3 * maxTrackingError(nominal.trace));
  EXPECT_NEAR(maxTrackingError(heavy.trace), maxTrackingError(heavyModel.trace),
              0.15 * maxTrackingError(heavyModel.trace));
  // The torques differ: the plant needs more than the model believes.
  double tauNom = 0, tauHeavy = 0;
  for (const auto& r : nominal.trace.rows) tauNom = std::max(tauNom, std::abs(r[kTau1]));
  for (const auto& r : heavy.trace.rows) tauHeavy = std::max(tauHeavy, std::abs(r[kTau1]));
  EXPECT_GT(tauHeavy, tauNom);
}

}  // namespace
}  // namespace fivebar
