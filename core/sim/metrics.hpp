#pragma once
// The paper's benchmarks (section V), computed from a trace:
//   d(t) = dist(x_act(t), x_traj) (eq. 23) against the current part's reference path,
//   d_max, the distortion area Delta_A against the extrapolated path x*_traj,
//   the lateral part of the distortion (distance to x*_traj), |Delta xdot|_max, |delta|_max,
//   the cycle time and the time in saturation.

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/control/trajectory.hpp"
#include "core/sim/trace.hpp"

namespace fivebar {

struct PartMetrics {
  double d_max = 0, area = 0, d_lat_max = 0;
  /// The end-point overshoot: the largest distance of E beyond the part's end point along the
  /// path's end tangent, (x - p_end) . t_end, over the rows of the part from the time the
  /// reference is past the middle of the part's motion (0 when E never passes the end), m.
  double overshoot = 0;
  double settle_time = std::numeric_limits<double>::quiet_NaN();  ///< from the part's start
};

struct Metrics {
  double d_max = 0;      ///< m
  double area = 0;       ///< Delta_A, m^2
  double d_lat_max = 0;  ///< m
  double dxd_max = 0;    ///< |xdot_ref - xdot_act|_max, m/s
  double delta_max = 0;  ///< |v - u|_max, m/s^2
  double u_max_abs = 0;  ///< max |u_i| reached (for the describing-function marker), m/s^2
  double cycle_time = std::numeric_limits<double>::quiet_NaN();  ///< s; NaN: end not reached
  double t_sat = 0;      ///< time with some axis saturated, s
  double overshoot = 0;  ///< the largest end-point overshoot of the parts (PartMetrics), m
  std::vector<PartMetrics> parts;
  bool diverged = false;
  double t_diverged = std::numeric_limits<double>::quiet_NaN();
  std::string reason;
};

/// Metric names, as in the tables and JSON: d_max, area, d_lat_max, dxd_max, delta_max,
/// cycle_time, t_sat, overshoot.
const std::vector<std::string>& metricNames();
double metricValue(const Metrics& m, const std::string& name);
std::string metricUnit(const std::string& name);
std::string metricLabel(const std::string& name);

/// The metrics computed as a run goes, row by row, in bounded state (a run of any length keeps
/// the same few numbers per part): the same arithmetic in the same order as a pass over the
/// whole trace, so result() after the rows of a trace equals computeMetrics of that trace bit
/// for bit. Settling needs no look back: the last time outside the tolerance is kept, and each
/// row's time in saturation is added when the next row's time is known.
class MetricsAccumulator {
 public:
  /// What the metrics read of one row (a run without a trace builds no row: Simulation).
  struct Sample {
    double t = 0;
    int part = 0;
    int segment = 0;     ///< the row's segment (the overshoot is counted past a part's middle)
    Vec2 x_ref;          ///< x_ref, y_ref
    Vec2 x, xd, xd_ref;  ///< the row's x, y; vx, vy; vx_ref, vy_ref
    Vec2 u, v, u_max;    ///< u_x, u_y; v_x, v_y; u_max_x, u_max_y
  };
  /// traj must outlive the accumulator.
  MetricsAccumulator(const Trajectory& traj, double settle_tolerance);
  /// The next row (rows in time order). pp: traj.project(row's part, row's x), when the caller
  /// has it already.
  void add(const Trace::Row& r);
  void add(const Trace::Row& r, const PathProjection& pp);
  /// The same for the row's values alone: add(r, pp) is add(sample of r, pp), bit for bit.
  void add(const Sample& s, const PathProjection& pp);
  /// The metrics of the rows so far (the accumulator goes on).
  Metrics result() const;
  long rows() const { return rows_; }

 private:
  bool pastMiddle(int part, int segment, const Vec2& xref) const;
  const Trajectory* traj_;
  double tol_;
  Vec2 finalPoint_ = Vec2::Zero();
  Metrics m_;  ///< the running maxima and t_sat; parts[].d_max and d_lat_max
  std::vector<double> partLastOutside_, partAreaSigned_;
  /// Per part: the motion's segment index, its end tangent, and whether the reference has
  /// passed the motion's middle (from then on the overshoot counts).
  std::vector<int> partMotionIndex_;
  std::vector<Vec2> partEndTangent_;
  std::vector<char> partArmed_;
  double lastOutside_ = -1;
  double prevIntegrand_ = 0;
  int prevPart_ = -1;
  long rows_ = 0;
  double t0_ = 0, tPrev_ = 0, Ts_ = 0;  ///< first and previous row's time; rows[1] - rows[0]
  bool prevSaturated_ = false;          ///< the previous row's t_sat waits for this row's time
};

/// The metrics of a whole trace (a telemetry trace, a test's hand-made one): a
/// MetricsAccumulator fed every row.
Metrics computeMetrics(const Trace& tr, const Trajectory& traj, double settle_tolerance);
/// The time each axis (x, y) spends saturated, |u_i| > u_max,i, each row counting one sample
/// period Ts. Per axis, unlike Metrics::t_sat (either axis, held until the next row's time).
std::array<double, 2> axisSaturationTime(const Trace& tr, double Ts);
nlohmann::json toJson(const Metrics& m);

}  // namespace fivebar
