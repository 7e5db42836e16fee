// Properties of the direct and inverse kinematics (paper section II-B, Fig. 2): round trips over
// the workspace in every assembly and working mode, the mode conventions, the elbows and the
// passive joint angles.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "model_test_support.hpp"

namespace fivebar::test {
namespace {

constexpr double kPi = std::numbers::pi;

/// The working mode of leg i seen at (q, E): the side of A_i -> E the crank lies on.
int workingModeOf(const RobotParams& p, int i, const Vec2& q, const Vec2& E) {
  const Vec2 crank(std::cos(q[i]), std::sin(q[i]));
  return cross2(E - p.A[i], crank) > 0 ? +1 : -1;
}

/// The assembly mode seen at (B, E): the side of B_0 -> B_1 that E lies on.
int assemblyModeOf(const std::array<Vec2, 2>& B, const Vec2& E) {
  return cross2(B[1] - B[0], E - B[0]) > 0 ? +1 : -1;
}

TEST(Kinematics, InverseThenForwardReturnsThePoseOverTheWorkspace) {
  const FiveBar robot;
  const auto grid = workspaceGrid(robot);
  std::printf("[ measured ] default workspace grid (1 cm): %zu accepted poses\n", grid.size());
  ASSERT_GT(grid.size(), 200u);
  Worst fk("|forward(inverse(E)) - E| (m)", 1e-12);
  Worst kfk("|kinematics(q).E - forward(q)| (m)", 1e-13);
  for (const Vec2& E : grid) {
    const Vec2 q = robot.inverse(E);
    Vec2 q2, E2;
    ASSERT_TRUE(robot.tryInverse(E, q2));
    EXPECT_EQ(q, q2);  // the throwing and the non-throwing forms are one computation
    ASSERT_TRUE(robot.tryForward(q, E2));
    fk.add((robot.forward(q) - E).norm(), str(E));
    fk.add((E2 - E).norm(), str(E));
    Kinematics k;
    ASSERT_TRUE(robot.kinematics(q, k));
    kfk.add((k.E - robot.forward(q)).norm(), str(E));
  }
}

TEST(Kinematics, ForwardThenInverseReturnsQ) {
  // Sample the joint space directly; keep the configurations that lie in the configured working
  // modes (told apart geometrically, not by inverse()) and whose pose the robot accepts.
  const FiveBar robot;
  const RobotParams& p = robot.params();
  const int n = 300;
  int accepted = 0;
  Worst ik("|inverse(forward(q)) - q| (rad, wrapped)", 1e-9);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec2 q(-kPi + 2 * kPi * i / n, -kPi + 2 * kPi * j / n);
      Vec2 E;
      if (!robot.tryForward(q, E)) continue;
      // E lies on the configured side of B_0 -> B_1 (unless the rods are exactly aligned).
      const auto B = robot.elbows(q);
      if (std::abs(cross2(B[1] - B[0], E - B[0])) > 1e-9) {
        EXPECT_EQ(assemblyModeOf(B, E), p.assembly_mode) << str(q);
      }
      if (workingModeOf(p, 0, q, E) != p.working_mode[0] ||
          workingModeOf(p, 1, q, E) != p.working_mode[1] || !robot.poseOk(E))
        continue;
      ++accepted;
      ik.add(wrapAngles(robot.inverse(E) - q).norm(), str(q));
    }
  std::printf("[ measured ] joint grid %dx%d: %d configurations in the configured modes\n", n, n,
              accepted);
  EXPECT_GT(accepted, 200);
}

TEST(Kinematics, EveryAssemblyAndWorkingModeRoundTripsAndDiffers) {
  int total = 0;
  for (int am : {+1, -1})
    for (int w0 : {+1, -1})
      for (int w1 : {+1, -1}) {
        RobotParams p;
        p.assembly_mode = am;
        p.working_mode = {w0, w1};
        const FiveBar robot(p);
        RobotParams pa = p;
        pa.assembly_mode = -am;
        const FiveBar other_assembly(pa);
        std::array<RobotParams, 2> pw{p, p};  // the other working mode of one leg
        pw[0].working_mode[0] = -w0;
        pw[1].working_mode[1] = -w1;
        const std::array<FiveBar, 2> other_working{FiveBar(pw[0]), FiveBar(pw[1])};
        const std::string mode = "assembly " + std::to_string(am) + ", working (" +
                                 std::to_string(w0) + ", " + std::to_string(w1) + ")";
        const auto grid = workspaceGrid(robot, 0.02);
        std::printf("[ measured ] %s: %zu accepted poses (2 cm grid)\n", mode.c_str(), grid.size());
        // Every mode has poses (elbows inward with E on the far side of B_0 B_1 only a few).
        EXPECT_GE(grid.size(), 10u) << mode;
        total += static_cast<int>(grid.size());
        double min_other_E = std::numeric_limits<double>::infinity(), min_other_q = min_other_E;
        for (const Vec2& E : grid) {
          const Vec2 q = robot.inverse(E);
          const auto B = robot.elbows(q);
          // Round trip and the conventions of the modes.
          EXPECT_LT((robot.forward(q) - E).norm(), 1e-12) << mode << " at " << str(E);
          EXPECT_EQ(assemblyModeOf(B, E), am) << mode << " at " << str(E);
          EXPECT_EQ(workingModeOf(p, 0, q, E), w0) << mode << " at " << str(E);
          EXPECT_EQ(workingModeOf(p, 1, q, E), w1) << mode << " at " << str(E);
          // The other assembly mode: the other intersection of the rod circles.
          const Vec2 E2 = other_assembly.forward(q);
          for (int i = 0; i < 2; ++i)
            EXPECT_NEAR((E2 - B[i]).norm(), p.rod[i], 1e-12) << mode << " at " << str(E);
          EXPECT_EQ(assemblyModeOf(B, E2), -am) << mode << " at " << str(E);
          min_other_E = std::min(min_other_E, (E2 - E).norm());
          // The other working mode of each leg: that crank only, to the mirror image about A_i ->
          // E.
          for (int i = 0; i < 2; ++i) {
            const Vec2 q2 = other_working[i].inverse(E);
            EXPECT_EQ(q2[1 - i], q[1 - i]) << mode << " at " << str(E);
            min_other_q = std::min(min_other_q, std::abs(wrapAngle(q2[i] - q[i])));
            const Vec2 Bi = p.A[i] + p.crank[i] * Vec2(std::cos(q2[i]), std::sin(q2[i]));
            EXPECT_NEAR((E - Bi).norm(), p.rod[i], 1e-12) << mode << " at " << str(E);
            EXPECT_EQ(workingModeOf(p, i, q2, E), pw[i].working_mode[i])
                << mode << " at " << str(E);
          }
        }
        // Clear of the singularities the two solutions are well apart.
        EXPECT_GT(min_other_E, 1e-3) << mode;
        EXPECT_GT(min_other_q, 1e-2) << mode;
        std::printf(
            "[ measured ] %s: closest other-assembly pose %.3g m, other-working-mode angle %.3g "
            "rad\n",
            mode.c_str(), min_other_E, min_other_q);
      }
  EXPECT_GT(total, 6 * 200);
}

TEST(Kinematics, ElbowsAndPassiveAnglesCloseTheLoops) {
  const FiveBar robot;
  const RobotParams& p = robot.params();
  const auto grid = workspaceGrid(robot, 0.02);
  ASSERT_GT(grid.size(), 200u);
  Worst loop("|B_i + l2_i (cos, sin)(theta_i) - E| (m)", 1e-13);
  Worst crank("| |B_i - A_i| - l1_i | (m)", 1e-15);
  for (const Vec2& E : grid) {
    const Vec2 q = robot.inverse(E);
    const auto B = robot.elbows(q);
    const Vec2 th = robot.passiveAngles(q);
    const Kinematics k = kin(robot, q);
    for (int i = 0; i < 2; ++i) {
      loop.add((B[i] + p.rod[i] * Vec2(std::cos(th[i]), std::sin(th[i])) - E).norm(), str(E));
      crank.add(std::abs((B[i] - p.A[i]).norm() - p.crank[i]), str(E));
      EXPECT_LT((k.B[i] - B[i]).norm(), 1e-15);
      // The unit rod direction of Kinematics is the passive angle's direction.
      EXPECT_LT((k.r[i] - Vec2(std::cos(th[i]), std::sin(th[i]))).norm(), 1e-12);
    }
  }
}

}  // namespace
}  // namespace fivebar::test
