// Trajectory::eval finds the segment by a cursor or a binary search (issue #13, bounded work):
// every result must equal, bit for bit, the evaluation the code had before, which scanned the
// segments linearly from the back. That evaluation is kept here as an independent reference
// (its own copy of the profiles and of each segment's arithmetic), and the two are compared on
// random, monotone, boundary and out-of-range times for lines, arcs, rests and multi-part
// scenarios. The segments' start times must be the running sums of their durations, added in
// order (as before), so that boundaries fall where they did.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "control_test_util.hpp"
#include "core/control/trajectory.hpp"

namespace fivebar {
namespace {

using testing::arc;
using testing::line;
using testing::rest;

// ---- the reference: the linear search and the arithmetic of the code before the change ----
struct RefProfile {
  double s, ds, dds;
};
RefProfile refProfile(bool cycloidal, double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  if (cycloidal) {
    const double w = 2 * std::numbers::pi;
    return {tau - std::sin(w * tau) / w, 1 - std::cos(w * tau), w * std::sin(w * tau)};
  }
  const double t2 = tau * tau, t3 = t2 * tau;
  return {t3 * (10 - 15 * tau + 6 * t2), 30 * t2 * (1 - 2 * tau + t2),
          60 * tau * (1 - 3 * tau + 2 * t2)};
}

Reference referenceEval(const std::vector<Trajectory::Segment>& segs, double t) {
  Reference r;
  int i = static_cast<int>(segs.size()) - 1;
  while (i > 0 && t < segs[i].t0) --i;
  const Trajectory::Segment& g = segs[i];
  r.segment = i;
  r.part = g.part;
  if (g.kind == SegmentType::Rest) {
    r.x = g.p1;
    return r;
  }
  const double tau = (t - g.t0) / g.T;
  if (tau >= 1.0) {
    r.x = g.p1;
    return r;
  }
  const RefProfile pr = refProfile(g.cycloidal, tau);
  if (g.kind == SegmentType::Line) {
    const Vec2 d = g.p1 - g.p0;
    r.x = g.p0 + d * pr.s;
    r.xd = d * (pr.ds / g.T);
    r.xdd = d * (pr.dds / (g.T * g.T));
  } else {
    const double th = g.theta0 + g.dtheta * pr.s;
    const double w = g.dtheta * pr.ds / g.T, al = g.dtheta * pr.dds / (g.T * g.T);
    const Vec2 radial(std::cos(th), std::sin(th)), tang(-std::sin(th), std::cos(th));
    r.x = g.center + g.radius * radial;
    r.xd = g.radius * w * tang;
    r.xdd = g.radius * (al * tang - w * w * radial);
  }
  return r;
}

bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

::testing::AssertionResult identical(const Reference& a, const Reference& b, double t) {
  const double va[6] = {a.x.x(), a.x.y(), a.xd.x(), a.xd.y(), a.xdd.x(), a.xdd.y()};
  const double vb[6] = {b.x.x(), b.x.y(), b.xd.x(), b.xd.y(), b.xdd.x(), b.xdd.y()};
  for (int k = 0; k < 6; ++k)
    if (!sameBits(va[k], vb[k]))
      return ::testing::AssertionFailure()
             << "t = " << t << ": component " << k << " is " << va[k] << ", the reference " << vb[k]
             << " (segment " << a.segment << " vs " << b.segment << ")";
  if (a.segment != b.segment || a.part != b.part)
    return ::testing::AssertionFailure()
           << "t = " << t << ": segment/part " << a.segment << "/" << a.part << ", the reference "
           << b.segment << "/" << b.part;
  return ::testing::AssertionSuccess();
}

/// Every way of asking: eval(t), a cursor following monotone times, a cursor left wherever the
/// previous (random) time put it.
void expectMatchesReference(const Trajectory& tr, std::uint32_t seed) {
  const auto& segs = tr.segments();
  const double T = tr.duration();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.05 * T, 1.05 * T);
  std::vector<double> times;
  for (int i = 0; i < 3000; ++i) times.push_back(u(rng));
  // The boundaries themselves, and the doubles just beside them.
  for (const auto& g : segs)
    for (double b : {g.t0, g.t0 + g.T}) {
      times.push_back(b);
      times.push_back(std::nextafter(b, -1e300));
      times.push_back(std::nextafter(b, 1e300));
    }
  times.push_back(-1e300);
  times.push_back(1e300);
  times.push_back(std::numeric_limits<double>::quiet_NaN());
  times.push_back(std::numeric_limits<double>::infinity());
  times.push_back(-std::numeric_limits<double>::infinity());

  std::size_t jumpy = 0;
  for (double t : times) {
    const Reference ref = referenceEval(segs, t);
    ASSERT_TRUE(identical(tr.eval(t), ref, t));
    ASSERT_TRUE(identical(tr.eval(t, jumpy), ref, t));
  }
  std::vector<double> sorted(times.begin(), times.end() - 5);  // the finite ones
  std::sort(sorted.begin(), sorted.end());
  // A run's samples: n * Ts, monotone.
  for (double Ts : {2.5e-4, 1e-3})
    for (long n = 0; n * Ts <= T * 1.02; ++n) sorted.push_back(static_cast<double>(n) * Ts);
  std::sort(sorted.begin(), sorted.end());
  std::size_t cursor = 0;
  for (double t : sorted) ASSERT_TRUE(identical(tr.eval(t, cursor), referenceEval(segs, t), t));
}

void expectStartsAreRunningSums(const Trajectory& tr) {
  double t = 0;
  for (const auto& g : tr.segments()) {
    EXPECT_TRUE(sameBits(g.t0, t)) << g.t0 << " vs " << t;
    t += g.T;
  }
  EXPECT_TRUE(sameBits(tr.duration(), t));
}

TEST(TrajectorySearch, LineEqualsTheLinearSearch) {
  const Trajectory tr = Trajectory::build(Vec2(0.0, 0.3), {line(Vec2(0.1, 0.3), 10.0)});
  expectStartsAreRunningSums(tr);
  expectMatchesReference(tr, 1);
}

TEST(TrajectorySearch, ArcEqualsTheLinearSearch) {
  SegmentSpec a = arc(Vec2(0.05, 0.32), 1.4, 12.0);
  a.profile = ProfileKind::Cycloidal;
  const Trajectory tr = Trajectory::build(Vec2(-0.05, 0.28), {a, arc(Vec2(0.0, 0.3), -2.0, 9.0)});
  expectStartsAreRunningSums(tr);
  expectMatchesReference(tr, 2);
}

TEST(TrajectorySearch, RestsAndLinesEqualTheLinearSearch) {
  const Trajectory tr = Trajectory::build(
      Vec2(0.1, 0.25), {rest(0.05), rest(1e-3), line(Vec2(0.0, 0.3), 5.0, 0.3), rest(0.2)});
  expectStartsAreRunningSums(tr);
  expectMatchesReference(tr, 3);
}

TEST(TrajectorySearch, BuiltinAndMultiPartScenariosEqualTheLinearSearch) {
  for (ScenarioKind k : {ScenarioKind::Paper, ScenarioKind::Mild, ScenarioKind::Severe}) {
    ScenarioParams s;
    s.builtin = k;
    s.speed_factor = 1.3;
    const Trajectory tr = Trajectory::fromScenario(s);
    expectStartsAreRunningSums(tr);
    expectMatchesReference(tr, 4 + static_cast<int>(k));
    // With the approach line that a controller puts first.
    const Trajectory ap = Trajectory::fromScenario(s, Vec2(0.0, 0.3));
    expectStartsAreRunningSums(ap);
    expectMatchesReference(ap, 40 + static_cast<int>(k));
  }
}

TEST(TrajectorySearch, ManySegmentsEqualTheLinearSearch) {
  // 600 segments: lines, arcs (both profiles) and rests of uneven lengths, many parts; the
  // start times grow to where their sums round.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> len(1e-4, 0.05);
  std::vector<SegmentSpec> specs;
  const Vec2 a(0.05, 0.30), b(-0.05, 0.32);
  for (int i = 0; i < 600; ++i) {
    switch (i % 4) {
      case 0:
        specs.push_back(line(b, 0, len(rng)));
        break;
      case 1: {
        SegmentSpec s = arc(Vec2(-0.05, 0.34), i % 8 == 1 ? 0.7 : -0.7, 0, len(rng));
        if (i % 3 == 0) s.profile = ProfileKind::Cycloidal;
        specs.push_back(s);
        break;
      }
      case 2:
        specs.push_back(rest(len(rng)));
        break;
      default:
        specs.push_back(line(a, 0, len(rng)));
    }
  }
  const Trajectory tr = Trajectory::build(a, specs, 1.7);
  ASSERT_GT(tr.parts(), 400);
  expectStartsAreRunningSums(tr);
  expectMatchesReference(tr, 11);
}

}  // namespace
}  // namespace fivebar
