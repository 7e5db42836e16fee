// C^2-continuous references (section IV-B: {x_ref, xdot_ref, xddot_ref}): continuity across
// segment boundaries, derivatives consistent with finite differences of x, the peak
// acceleration a segment asks for, arcs on their circle, and the scenario checks (a segment
// leaving the workspace or passing a singular pose is refused naming the segment).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "control_test_util.hpp"
#include "core/common/error.hpp"
#include "core/control/trajectory.hpp"
#include "core/params/param_json.hpp"

namespace fivebar {
namespace {

using testing::arc;
using testing::line;
using testing::rest;

constexpr double kTs = 2.5e-4;
const double kPi = std::numbers::pi;

/// A line, an arc (cycloidal), a rest, a line back: every kind of boundary.
Trajectory mixed() {
  SegmentSpec a = arc(Vec2(0.05, 0.32), 1.4, 12.0);
  a.profile = ProfileKind::Cycloidal;
  return Trajectory::build(Vec2(-0.05, 0.28),
                           {rest(0.02), line(Vec2(0.05, 0.25), 15.0), a, rest(0.03),
                            line(Vec2(-0.05, 0.28), 20.0), rest(0.02)});
}

struct Bounds {
  double v = 0, a = 0, j = 0;  // max |xdot|, |xddot|, |jerk| over the segment interiors
};
Bounds interiorBounds(const Trajectory& tr) {
  Bounds b;
  const double h = 1e-6;
  for (const auto& g : tr.segments()) {
    for (int k = 1; k < 2000; ++k) {
      const double t = g.t0 + g.T * k / 2000.0;
      if (t + h >= g.t0 + g.T) continue;
      const Reference r = tr.eval(t), r2 = tr.eval(t + h);
      b.v = std::max(b.v, r.xd.norm());
      b.a = std::max(b.a, r.xdd.norm());
      b.j = std::max(b.j, (r2.xdd - r.xdd).norm() / h);
    }
  }
  return b;
}

TEST(Trajectory, ContinuousUpToAccelerationAcrossBoundaries) {
  for (const Trajectory& tr : {mixed(), Trajectory::fromScenario(ScenarioParams{})}) {
    const Bounds b = interiorBounds(tr);
    ASSERT_GT(b.j, 0);
    const auto& segs = tr.segments();
    for (size_t i = 1; i < segs.size(); ++i) {
      const double tb = segs[i].t0;
      // Half a sample either side: the jumps are what the bounded next derivative allows, O(Ts).
      const Reference l = tr.eval(tb - kTs / 2), r = tr.eval(tb + kTs / 2);
      EXPECT_LE((r.x - l.x).norm(), 1.01 * b.v * kTs + 1e-15) << "boundary " << i;
      EXPECT_LE((r.xd - l.xd).norm(), 1.01 * b.a * kTs + 1e-12) << "boundary " << i;
      EXPECT_LE((r.xdd - l.xdd).norm(), 1.01 * b.j * kTs + 1e-9) << "boundary " << i;
      // And at the boundary itself, no jump at all in the acceleration (a rest has xddot = 0).
      const Reference l0 = tr.eval(tb - 1e-9), r0 = tr.eval(tb + 1e-9);
      EXPECT_LE((r0.xdd - l0.xdd).norm(), 2e-9 * b.j + 1e-9) << "boundary " << i;
      EXPECT_LE((r0.xd - l0.xd).norm(), 2e-9 * b.a + 1e-12) << "boundary " << i;
      EXPECT_LE((r0.x - l0.x).norm(), 2e-9 * b.v + 1e-15) << "boundary " << i;
    }
    // Starts and ends at rest.
    EXPECT_EQ(tr.eval(0).xd.norm(), 0.0);
    EXPECT_EQ(tr.eval(tr.duration()).xd.norm(), 0.0);
    EXPECT_EQ(tr.eval(tr.duration()).xdd.norm(), 0.0);
  }
}

TEST(Trajectory, DerivativesMatchFiniteDifferences) {
  const Trajectory tr = mixed();
  const Bounds b = interiorBounds(tr);
  const double h = 1e-5;
  for (const auto& g : tr.segments()) {
    if (g.kind == SegmentType::Rest) continue;
    for (int k = 1; k < 400; ++k) {
      const double t = g.t0 + g.T * k / 400.0;
      const Reference m = tr.eval(t - h), c = tr.eval(t), p = tr.eval(t + h);
      const Vec2 fdV = (p.x - m.x) / (2 * h), fdA = (p.xd - m.xd) / (2 * h);
      EXPECT_LE((fdV - c.xd).norm(), 1e-6 * b.v) << g.kind << " at t = " << t;
      EXPECT_LE((fdA - c.xdd).norm(), 1e-5 * b.a) << g.kind << " at t = " << t;
    }
  }
}

double densePeakComponent(const Trajectory& tr, int seg) {
  const auto& g = tr.segments()[static_cast<size_t>(seg)];
  double peak = 0;
  for (int k = 0; k <= 20000; ++k)
    peak = std::max(peak, tr.eval(g.t0 + g.T * k / 20000.0).xdd.cwiseAbs().maxCoeff());
  return peak;
}

TEST(Trajectory, PeakAccelerationIsTheRequestedOne) {
  for (const ProfileKind profile : {ProfileKind::Quintic, ProfileKind::Cycloidal}) {
    SegmentSpec l = line(Vec2(0.25, 0.40), 20.0);
    l.profile = profile;
    SegmentSpec a = arc(Vec2(0.15, 0.32), -2.0, 15.0);
    a.profile = profile;
    const Trajectory tr = Trajectory::build(Vec2(0.05, 0.30), {l, a, rest(0.01)});
    EXPECT_NEAR(densePeakComponent(tr, 0), 20.0, 1e-6 * 20) << profile;
    EXPECT_NEAR(densePeakComponent(tr, 1), 15.0, 1e-4 * 15) << profile;
    EXPECT_NEAR(tr.peakAcceleration(), 20.0, 1e-3 * 20) << profile;
    // speed_factor multiplies the peak accelerations and divides durations by its root.
    const Trajectory fast = Trajectory::build(Vec2(0.05, 0.30), {l, a, rest(0.01)}, 4.0);
    EXPECT_NEAR(densePeakComponent(fast, 0), 80.0, 1e-6 * 80) << profile;
    EXPECT_NEAR(fast.segments()[0].T, tr.segments()[0].T / 2, 1e-12) << profile;
  }
  // The built-in paper scenario: part 1 at 0.7 x 25, part 2 at 1.1 x 25 m/s^2 (dominant axis).
  const Trajectory paper = Trajectory::fromScenario(ScenarioParams{});
  EXPECT_NEAR(densePeakComponent(paper, 1), 0.7 * 25, 1e-6 * 25);
  EXPECT_NEAR(densePeakComponent(paper, 3), 1.1 * 25, 1e-6 * 25);
  // A given duration wins over peak_accel.
  const Trajectory timed = Trajectory::build(Vec2(0.05, 0.30), {line(Vec2(0.1, 0.3), 0, 0.125)});
  EXPECT_DOUBLE_EQ(timed.segments()[0].T, 0.125);
  EXPECT_DOUBLE_EQ(timed.duration(), 0.125);
}

TEST(Trajectory, ArcsStayOnTheirCircle) {
  const Vec2 c(0.0, 0.32), start(0.08, 0.32);
  const double R = 0.08;
  for (double angle : {1.5, -2.5}) {
    const Trajectory tr = Trajectory::build(start, {arc(c, angle, 10.0), rest(0.01)});
    const auto& g = tr.segments()[0];
    EXPECT_NEAR(g.radius, R, 1e-15);
    const Vec2 end = c + R * Vec2(std::cos(angle), std::sin(angle));
    EXPECT_LT((g.p1 - end).norm(), 1e-15);
    EXPECT_LT((tr.eval(g.t0 + g.T).x - end).norm(), 1e-15);
    double swept = 0;
    Vec2 prev = start - c;
    for (int k = 1; k <= 1000; ++k) {
      const Reference r = tr.eval(g.t0 + g.T * k / 1000.0);
      const Vec2 rel = r.x - c;
      EXPECT_NEAR(rel.norm(), R, 1e-14);
      EXPECT_LT(std::abs(rel.dot(r.xd)), 1e-14);  // velocity tangent
      if (k < 1000) {
        EXPECT_GT(angle * (rel.x() * r.xd.y() - rel.y() * r.xd.x()), 0);  // turning the right way
      }
      swept += std::atan2(prev.x() * rel.y() - prev.y() * rel.x(), prev.dot(rel));
      prev = rel;
    }
    EXPECT_NEAR(swept, angle, 1e-12);
    // The projection onto the arc's path: a point off the circle by 1 mm inside the swept range.
    const Reference mid = tr.eval(g.t0 + g.T / 2);
    const Vec2 off = mid.x + 1e-3 * (mid.x - c).normalized();
    const PathProjection pp = tr.project(0, off);
    EXPECT_NEAR(pp.dist, 1e-3, 1e-12);
    EXPECT_NEAR(pp.dist_extended, 1e-3, 1e-12);
    EXPECT_NEAR(std::abs(pp.tangent.dot(mid.xd.normalized())), 1.0, 1e-12);
    EXPECT_GT(pp.tangent.dot(mid.xd), 0);
  }
}

TEST(Trajectory, LineProjectionClampsToTheSegment) {
  const Trajectory tr = Trajectory::build(Vec2(0.0, 0.3), {line(Vec2(0.1, 0.3), 10.0)});
  const PathProjection before = tr.project(0, Vec2(-0.003, 0.304));
  EXPECT_NEAR(before.dist, 5e-3, 1e-15);
  EXPECT_NEAR(before.dist_extended, 4e-3, 1e-15);
  EXPECT_NEAR(before.tangent.x(), 1.0, 1e-15);
}

ParamError expectScenarioError(const ParamSet& p) {
  try {
    Simulation sim(p);
  } catch (const ParamError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParamError";
  return ParamError("-", "-", "-");
}

TEST(Trajectory, SegmentLeavingTheWorkspaceIsRefusedByIndex) {
  // Segment 2 goes out of reach (|E - A| > crank + rod = 0.6 m).
  const ParamSet p = testing::customParams(
      Vec2(0.1, 0.25),
      {rest(0.05), line(Vec2(0.0, 0.4), 10.0), line(Vec2(0.0, 0.7), 10.0), rest(0.05)},
      AwMode::Awca, PlantType::Ideal);
  const ParamError e = expectScenarioError(p);
  EXPECT_EQ(e.field().rfind("scenario.segments[2]", 0), 0u) << e.what();
  // The first refused sample is out of reach or, just before, a stretched leg: either way the
  // message says what was expected and which point came.
  EXPECT_NE(std::string(e.what()).find("inside the workspace"), std::string::npos) << e.what();
  EXPECT_NE(e.value().find("the point ("), std::string::npos) << e.what();
}

TEST(Trajectory, SegmentThroughASingularPoseIsRefusedByIndex) {
  // Both ends are fine, the middle passes (-0.1, 0.1) where leg 0 is folded (|E - A_0| = rod -
  // crank); also an arc through a stretched leg 1 (|E - A_1| = 0.6 m at (-0.38, 0.36)).
  FiveBar robot;
  ASSERT_TRUE(robot.poseOk(Vec2(-0.2, 0.1)));
  ASSERT_TRUE(robot.poseOk(Vec2(0.0, 0.1)));
  const ParamSet p = testing::customParams(Vec2(0.0, 0.25),
                                           {line(Vec2(0.0, 0.1), 5.0), line(Vec2(-0.2, 0.1), 5.0)},
                                           AwMode::Awca, PlantType::Ideal);
  const ParamError e = expectScenarioError(p);
  EXPECT_EQ(e.field().rfind("scenario.segments[1]", 0), 0u) << e.what();
  EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  // The same path stopping short of the fold is accepted.
  const ParamSet ok = testing::customParams(
      Vec2(0.0, 0.25), {line(Vec2(0.0, 0.1), 5.0), line(Vec2(-0.05, 0.1), 5.0)}, AwMode::Awca,
      PlantType::Ideal);
  EXPECT_NO_THROW(Simulation{ok});
}

TEST(Trajectory, BuiltinScenariosPassTheWorkspaceCheck) {
  const FiveBar robot;
  for (const auto& b : builtinScenarios()) {
    ScenarioParams s;
    s.builtin = parseEnum<ScenarioKind>(b.name, "scenario.builtin");
    EXPECT_NO_THROW(Trajectory::fromScenario(s).check(robot)) << b.name;
  }
}

TEST(Trajectory, BadSegmentsAreNamed) {
  const auto field = [](const std::vector<SegmentSpec>& segs) {
    try {
      Trajectory::build(Vec2(0.0, 0.3), segs);
    } catch (const ParamError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  EXPECT_EQ(field({line(Vec2(0.1, 0.3), 10), line(Vec2(0.1, 0.3), 10)}), "scenario.segments[1].to");
  EXPECT_EQ(field({line(Vec2(0.1, 0.3), 10), rest(0)}), "scenario.segments[1].duration");
  EXPECT_EQ(field({rest(0.1), line(Vec2(0.1, 0.3), 0, 0)}), "scenario.segments[1].duration");
  EXPECT_EQ(field({arc(Vec2(0.1, 0.3), 0.0, 10)}), "scenario.segments[0].angle");
  EXPECT_EQ(field({arc(Vec2(0.0, 0.3), 1.0, 10)}), "scenario.segments[0].center");
  // A profile is an enum now: an unknown name is refused (and named) when the JSON is read.
  nlohmann::json j = toJson(testing::customParams(Vec2(0.0, 0.3), {line(Vec2(0.1, 0.3), 10)},
                                                  AwMode::Awca, PlantType::Ideal));
  j["scenario"]["segments"][0]["profile"] = "cubic";
  try {
    paramsFromJson(j);
    ADD_FAILURE() << "profile \"cubic\" accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "scenario.segments[0].profile");
  }
  EXPECT_EQ(field({rest(0.1)}), "scenario.segments");
}

}  // namespace
}  // namespace fivebar
