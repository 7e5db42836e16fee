// Poses near each kind of singularity (a leg stretched, a leg folded, the two rods aligned) and
// poses outside the workspace: found numerically, refused with a KinematicsError whose kind and
// message name the problem (checkPose, checkedKinematics, inverse, poseOk). Also the singularity
// measures against an independent geometric computation.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "model_test_support.hpp"

namespace fivebar::test {
namespace {

using Kind = KinematicsError::Kind;

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// Calls f, expecting a KinematicsError of `kind` whose message contains every `parts`.
template <class F>
void expectKinematicsError(F f, Kind kind, std::initializer_list<const char*> parts,
                           const std::string& where) {
  try {
    f();
    ADD_FAILURE() << where << ": no KinematicsError";
  } catch (const KinematicsError& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << where << ": " << e.what();
    for (const char* p : parts)
      EXPECT_TRUE(contains(e.what(), p)) << where << ": '" << p << "' not in: " << e.what();
  }
}

/// Pose on the ray from A_leg in direction angle `phi` at distance rho.
Vec2 onRay(const FiveBar& robot, int leg, double phi, double rho) {
  return robot.params().A[leg] + rho * Vec2(std::cos(phi), std::sin(phi));
}

/// Bisection for the edge of the accepted poses on the ray between rho_ok (accepted) and
/// rho_bad (refused). Returns a refused rho within 1e-12 m of the edge.
double bisectEdge(const FiveBar& robot, int leg, double phi, double rho_ok, double rho_bad) {
  EXPECT_TRUE(robot.poseOk(onRay(robot, leg, phi, rho_ok)));
  EXPECT_FALSE(robot.poseOk(onRay(robot, leg, phi, rho_bad)));
  while (std::abs(rho_bad - rho_ok) > 1e-12) {
    const double mid = 0.5 * (rho_ok + rho_bad);
    (robot.poseOk(onRay(robot, leg, phi, mid)) ? rho_ok : rho_bad) = mid;
  }
  return rho_bad;
}

/// Checks that E is refused as a leg singularity of `leg`, with every entry point.
void expectLegSingular(const FiveBar& robot, const Vec2& E, int leg, const std::string& where) {
  const std::string leg_name = "leg " + std::to_string(leg);
  const std::initializer_list<const char*> parts = {"leg singularity", leg_name.c_str(),
                                                    "stretched or folded"};
  expectKinematicsError([&] { robot.checkPose(E); }, Kind::LegSingular, parts,
                        where + " checkPose");
  expectKinematicsError([&] { robot.checkedKinematics(robot.inverse(E)); }, Kind::LegSingular,
                        parts, where + " checkedKinematics");
  expectKinematicsError([&] { robot.checkPose(E, "segment 2"); }, Kind::LegSingular,
                        {"segment 2: "}, where + " checkPose with context");
  std::string why;
  EXPECT_FALSE(robot.poseOk(E, &why));
  EXPECT_TRUE(contains(why, "leg singularity")) << why;
  const SingularityMeasure s = robot.singularity(robot.inverse(E));
  EXPECT_LT(s.leg_sin[leg], robot.params().min_leg_sin) << where;
  EXPECT_GE(s.leg_sin[1 - leg], robot.params().min_leg_sin) << where;
  EXPECT_GE(s.rod_sin, robot.params().min_rod_sin) << where;
}

/// cos of the angle between crank and rod of `leg` at pose E: +1 stretched, -1 folded.
double crankRodCos(const FiveBar& robot, const Vec2& E, int leg) {
  const RobotParams& p = robot.params();
  const Vec2 B = robot.elbows(robot.inverse(E))[leg];
  return (B - p.A[leg]).dot(E - B) / (p.crank[leg] * p.rod[leg]);
}

TEST(Singularity, LegStretchedIsRefusedAndNamed) {
  const FiveBar robot;
  const RobotParams& p = robot.params();
  // Leg 0 reaching up-right, leg 1 up-left: walk out along the ray until the pose is refused.
  for (const auto& [leg, phi] : {std::pair{0, 1.05}, std::pair{1, std::numbers::pi - 1.05}}) {
    const double reach = p.crank[leg] + p.rod[leg];
    const double edge = bisectEdge(robot, leg, phi, 0.45, reach - 1e-9);
    const Vec2 E = onRay(robot, leg, phi, 0.5 * (edge + reach));  // inside the refused band
    const std::string where = "leg " + std::to_string(leg) + " stretched at " + str(E);
    std::printf("[ measured ] %s: accepted up to |E - A| = %.9f m of %.2f\n", where.c_str(), edge,
                reach);
    EXPECT_GT((E - p.A[leg]).norm(), 0.999 * reach) << where;
    EXPECT_GT(crankRodCos(robot, E, leg), 0.99) << where;  // crank and rod in line, outward
    expectLegSingular(robot, E, leg, where);
  }
}

TEST(Singularity, LegFoldedIsRefusedAndNamed) {
  const FiveBar robot;
  const RobotParams& p = robot.params();
  // Walk in towards the motor axis until the rod folds back over the crank.
  for (const auto& [leg, phi] :
       {std::pair{0, std::numbers::pi / 2}, std::pair{1, std::numbers::pi / 2}}) {
    const double inner = p.rod[leg] - p.crank[leg];
    const double edge = bisectEdge(robot, leg, phi, 0.2, inner + 1e-9);
    const Vec2 E = onRay(robot, leg, phi, 0.5 * (edge + inner));
    const std::string where = "leg " + std::to_string(leg) + " folded at " + str(E);
    std::printf("[ measured ] %s: accepted down to |E - A| = %.9f m of %.2f\n", where.c_str(), edge,
                inner);
    EXPECT_LT((E - p.A[leg]).norm(), 1.01 * inner) << where;
    EXPECT_LT(crankRodCos(robot, E, leg), -0.99) << where;  // the rod doubles back over the crank
    expectLegSingular(robot, E, leg, where);
  }
}

TEST(Singularity, RodsAlignedIsRefusedAndNamed) {
  // Search the workspace for the pose (in the configured modes, legs well clear) where the two
  // rods are closest to parallel, measured geometrically: |sin(rod0, rod1)| = |r_0 x r_1|.
  const FiveBar robot;
  const RobotParams& p = robot.params();
  Vec2 best_E(0, 0);
  double best = 1;
  for (double x = -0.6; x <= 0.6; x += 0.0025)
    for (double y = -0.6; y <= 0.6; y += 0.0025) {
      const Vec2 E(x, y);
      Vec2 q, E2;
      if (!robot.tryInverse(E, q) || !robot.tryForward(q, E2) || (E2 - E).norm() > 1e-9) continue;
      const auto B = robot.elbows(q);
      bool legs_clear = true;
      for (int i = 0; i < 2; ++i)
        legs_clear =
            legs_clear && std::abs(cross2(B[i] - p.A[i], E - B[i])) / (p.crank[i] * p.rod[i]) > 0.2;
      const double rods = std::abs(cross2(E - B[0], E - B[1])) / (p.rod[0] * p.rod[1]);
      if (legs_clear && rods < best) {
        best = rods;
        best_E = E;
      }
    }
  std::printf("[ measured ] rods most nearly aligned at E = %s: |sin(rod0, rod1)| = %.3g\n",
              str(best_E).c_str(), best);
  ASSERT_LT(best, p.min_rod_sin);
  const std::initializer_list<const char*> parts = {"rod singularity", "rods", "aligned"};
  expectKinematicsError([&] { robot.checkPose(best_E); }, Kind::RodsAligned, parts, "checkPose");
  expectKinematicsError([&] { robot.checkedKinematics(robot.inverse(best_E)); }, Kind::RodsAligned,
                        parts, "checkedKinematics");
  EXPECT_FALSE(robot.poseOk(best_E));
  const SingularityMeasure s = robot.singularity(robot.inverse(best_E));
  EXPECT_NEAR(s.rod_sin, best, 1e-9);
  // The Jacobian blows up there (type-2 singularity): |J| ~ 1 / |sin(rod0, rod1)|.
  EXPECT_GT(kin(robot, robot.inverse(best_E)).J.norm(), 1.0 / (10 * best));
}

TEST(Singularity, OutsideTheWorkspaceIsOutOfReach) {
  const FiveBar robot;
  const RobotParams& p = robot.params();
  // Beyond the reach of both legs, beyond the reach of one, and inside a leg's inner hole.
  for (const Vec2& E : {Vec2(0.0, 0.8), Vec2(0.62, 0.05), Vec2(p.A[0] + Vec2(0.0, 0.05))}) {
    const std::string where = "E = " + str(E);
    expectKinematicsError([&] { robot.inverse(E); }, Kind::OutOfReach, {"out of reach"},
                          where + " inverse");
    expectKinematicsError([&] { robot.checkPose(E); }, Kind::OutOfReach, {"out of reach"},
                          where + " checkPose");
    expectKinematicsError([&] { robot.checkPose(E, "target"); }, Kind::OutOfReach,
                          {"target: ", "out of reach"}, where + " checkPose with context");
    Vec2 q;
    EXPECT_FALSE(robot.tryInverse(E, q)) << where;
    std::string why;
    EXPECT_FALSE(robot.poseOk(E, &why));
    EXPECT_TRUE(contains(why, "out of reach")) << why;
  }
  // Joint angles at which the rods cannot meet: with rods of 0.2 m the elbows at q = (pi, 0)
  // are 0.7 m apart. checkedKinematics, singularity and forward must say "out of reach".
  RobotParams short_rods;
  short_rods.rod = {0.2, 0.2};
  const FiveBar robot2(short_rods);
  const Vec2 q(std::numbers::pi, 0.0);
  const std::initializer_list<const char*> parts = {"rods cannot meet"};
  expectKinematicsError([&] { robot2.forward(q); }, Kind::OutOfReach, parts, "forward");
  expectKinematicsError([&] { robot2.checkedKinematics(q); }, Kind::OutOfReach, parts,
                        "checkedKinematics");
  expectKinematicsError([&] { robot2.singularity(q); }, Kind::OutOfReach, parts, "singularity");
  Kinematics k = kin(robot2, Vec2(1.5, 1.6));  // a reachable q first: k must not keep its E
  EXPECT_FALSE(robot2.kinematics(q, k));
  EXPECT_FALSE(std::isfinite(k.E.sum()));
}

TEST(Singularity, MeasuresAreTheCrankRodAndRodRodSines) {
  const FiveBar robot;
  const RobotParams& p = robot.params();
  Worst w("singularity measures vs |sin| from the geometry", 1e-12);
  for (const Vec2& E : workspaceGrid(robot, 0.02)) {
    const Vec2 q = robot.inverse(E);
    const auto B = robot.elbows(q);
    const SingularityMeasure s = robot.singularity(q);
    for (int i = 0; i < 2; ++i) {
      const double leg = std::abs(cross2(B[i] - p.A[i], E - B[i])) / (p.crank[i] * p.rod[i]);
      w.add(std::abs(s.leg_sin[i] - leg), str(E));
      EXPECT_GE(s.leg_sin[i], p.min_leg_sin);  // accepted poses are clear of the margins
    }
    w.add(std::abs(s.rod_sin - std::abs(cross2(E - B[0], E - B[1])) / (p.rod[0] * p.rod[1])),
          str(E));
    EXPECT_GE(s.rod_sin, p.min_rod_sin);
    EXPECT_NO_THROW(robot.checkedKinematics(q));
  }
  EXPECT_GT(w.count(), 3 * 200);
}

}  // namespace
}  // namespace fivebar::test
