// Every anti-windup strategy is transparent while nothing saturates (eq. 13c: y_l does not
// depend on K_A, K_D; the textbook schemes act only on v - u): the whole trace of each mode
// equals that of `linear` to rounding, on the `mild` scenario and on `paper` with a saturation
// bound too large to be reached. Bound: 1e-11 of each column's largest value (at least 1).
// Measured <= 7e-13 (backcalc, u on the model plant), else <= 7e-14: the algebraic-loop
// arithmetic differs from `linear` by an ulp, and the closed loop's gain from position to u
// (V1 V2 ~ 5e4 1/s^2) lifts a position ulp (5e-17 m) to ~1e-12 of u.

#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "control_test_util.hpp"

namespace fivebar {
namespace {

void expectTransparent(const ParamSet& base, const std::string& what) {
  const RunResult lin = simulate(base, AwMode::Linear);
  ASSERT_FALSE(lin.metrics.diverged) << what << ": " << lin.metrics.reason;
  // Precondition: the linear run stays inside the bounds, so nothing may differ.
  const double umaxSet = std::min(base.saturation.u_max[0], base.saturation.u_max[1]);
  ASSERT_LT(lin.metrics.u_max_abs, umaxSet) << what << ": the scenario saturates";
  const auto& names = traceColumnNames();
  for (const AwMode mode : allModes()) {
    if (mode == AwMode::Linear) continue;
    const RunResult r = simulate(base, mode);
    ASSERT_EQ(r.trace.size(), lin.trace.size()) << what << ", " << mode;
    double worstRel = 0;
    std::string worstCol = "-";
    for (int c = 0; c < kNumCols; ++c) {
      const double scale = std::max(1.0, testing::maxAbs(lin.trace, c));
      const double rel = testing::maxColumnDiff(r.trace, lin.trace, c) / scale;
      EXPECT_LE(rel, 1e-11) << what << ", mode " << mode << ", column " << names[c];
      if (rel > worstRel) {
        worstRel = rel;
        worstCol = names[c];
      }
    }
    std::cout << "[" << what << "] " << mode << ": worst relative column difference " << worstRel
              << " (" << worstCol << ")\n";
  }
}

TEST(Transparency, MildScenarioEveryModeEqualsLinear) {
  for (const PlantType plant : {PlantType::Ideal, PlantType::Model}) {
    const ParamSet p = testing::scenarioParams(ScenarioKind::Mild, AwMode::Linear, plant);
    expectTransparent(p, "mild/" + name(plant));
  }
}

TEST(Transparency, PaperScenarioWithLargeBoundEveryModeEqualsLinear) {
  for (const PlantType plant : {PlantType::Ideal, PlantType::Model}) {
    ParamSet p = testing::scenarioParams(ScenarioKind::Paper, AwMode::Linear, plant);
    // The paper scenario does exceed the default bound (else this case would test nothing new).
    ASSERT_GT(simulate(p, AwMode::Linear).metrics.u_max_abs, p.saturation.u_max[0]);
    p.saturation.u_max = {1e6, 1e6};
    expectTransparent(p, "paper, u_max 1e6/" + name(plant));
  }
}

TEST(Transparency, SaturatingRunsDoDiffer) {
  // The comparison above can fail: on `paper` with the default bound every mode departs from
  // linear in u (the saturation acts).
  const ParamSet p = testing::scenarioParams(ScenarioKind::Paper, AwMode::Linear, PlantType::Ideal);
  const RunResult lin = simulate(p, AwMode::Linear);
  for (const AwMode mode :
       {AwMode::Awcs, AwMode::Awca, AwMode::Clamping, AwMode::Backcalc, AwMode::Vector}) {
    const RunResult r = simulate(p, mode);
    EXPECT_GT(testing::maxColumnDiff(r.trace, lin.trace, kUx), 1.0) << mode;
  }
}

}  // namespace
}  // namespace fivebar
