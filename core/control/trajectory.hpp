#pragma once
// C^2-continuous reference trajectories (paper section IV-B: {x_ref, xdot_ref, xddot_ref}),
// built from straight lines, circular arcs and rests with smooth profiles, and the path
// geometry that the distortion metrics need (eq. 23 and Delta_A of section V).

#include <cstddef>
#include <string>
#include <vector>

#include "core/model/fivebar.hpp"
#include "core/params/param_set.hpp"

namespace fivebar {

struct Reference {
  Vec2 x = Vec2::Zero(), xd = Vec2::Zero(), xdd = Vec2::Zero();
  int segment = 0;  ///< index of the active segment
  int part = 0;     ///< index of the trajectory part (a motion and the rest after it)
};

/// Projection of a point onto a part's path.
struct PathProjection {
  double dist = 0;               ///< distance to the path itself (the bounded set x_traj, eq. 23)
  double dist_extended = 0;      ///< distance to the extrapolated path x*_traj (line / full circle)
  Vec2 tangent = Vec2::UnitX();  ///< unit tangent of the extrapolated path at the projection
};

class Trajectory {
 public:
  struct Segment {
    using Kind = SegmentType;
    Kind kind = Kind::Rest;
    ProfileKind profile = ProfileKind::Quintic;
    bool cycloidal = false;
    double t0 = 0, T = 0;
    Vec2 p0 = Vec2::Zero(), p1 = Vec2::Zero();  ///< start and end point
    Vec2 center = Vec2::Zero();
    double radius = 0, theta0 = 0, dtheta = 0;  ///< arc
    int part = 0;
  };

  /// Builds the trajectory; throws ParamError naming the segment ("scenario.segments[2]...").
  static Trajectory build(const Vec2& start, const std::vector<SegmentSpec>& specs,
                          double speed_factor = 1.0);
  /// The scenario of a parameter set (built-in, file or inline segments).
  static Trajectory fromScenario(const ScenarioParams& s);
  /// The scenario as a trajectory that starts at `from`: when `from` is more than 0.1 mm from
  /// the scenario's start, an approach line to the start comes first (peak acceleration
  /// 1 m/s^2 times the speed factor). *approachDuration (if given) receives its duration (0
  /// without approach): the scenario's own time is the trajectory's t - *approachDuration.
  /// This is what a controller runs on START from wherever the robot stands. Throws
  /// ParamError.
  static Trajectory fromScenario(const ScenarioParams& s, const Vec2& from,
                                 double* approachDuration = nullptr);

  /// The reference at time t: the last segment whose start time is <= t (the first for t < 0,
  /// the last for NaN). Binary search over the segments' start times: O(log n).
  Reference eval(double t) const;
  /// As eval(t), starting the search at *cursor (a segment index, 0 to begin with) and leaving
  /// the segment found there: O(1) amortized for non-decreasing t (a run's samples, the
  /// check's points), a binary search on a jump. The result does not depend on the cursor.
  Reference eval(double t, std::size_t& cursor) const;
  double duration() const { return duration_; }
  const std::vector<Segment>& segments() const { return segs_; }
  int parts() const { return parts_; }
  /// The motion segment that defines part p's path.
  const Segment& partPath(int p) const { return segs_[partMotion_[p]]; }
  /// Start time of part p's motion, and the end point of the whole part.
  double partStart(int p) const { return partPath(p).t0; }
  PathProjection project(int part, const Vec2& x) const;
  /// Checks every segment against the workspace and the singularity margins; throws
  /// ParamError naming the segment and the offending point. Linear in the segment count.
  void check(const FiveBar& robot) const;
  /// The largest |xddot_ref| component over the whole trajectory (m/s^2).
  double peakAcceleration() const;

 private:
  std::size_t locate(double t, std::size_t hint) const;
  Reference evalSegment(std::size_t i, double t) const;
  std::vector<Segment> segs_;
  std::vector<double> starts_;  ///< segs_[i].t0, contiguous for the search
  std::vector<int> partMotion_;
  int parts_ = 0;
  double duration_ = 0;
};

/// Names and descriptions of the built-in scenarios.
struct BuiltinScenario {
  std::string name, description;
};
const std::vector<BuiltinScenario>& builtinScenarios();
/// The built-in scenario as segments (start point in *start).
std::vector<SegmentSpec> builtinScenario(ScenarioKind kind, Vec2* start);

}  // namespace fivebar
