#include "core/sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fivebar {

const std::vector<std::string>& metricNames() {
  static const std::vector<std::string> n{"d_max",     "area",       "d_lat_max", "dxd_max",
                                          "delta_max", "cycle_time", "t_sat",     "overshoot"};
  return n;
}

double metricValue(const Metrics& m, const std::string& n) {
  if (n == "d_max") return m.d_max;
  if (n == "area") return m.area;
  if (n == "d_lat_max") return m.d_lat_max;
  if (n == "dxd_max") return m.dxd_max;
  if (n == "delta_max") return m.delta_max;
  if (n == "cycle_time") return m.cycle_time;
  if (n == "t_sat") return m.t_sat;
  if (n == "overshoot") return m.overshoot;
  return std::numeric_limits<double>::quiet_NaN();
}

std::string metricUnit(const std::string& n) {
  if (n == "d_max" || n == "d_lat_max" || n == "overshoot") return "mm";
  if (n == "area") return "mm^2";
  if (n == "dxd_max") return "m/s";
  if (n == "delta_max") return "m/s^2";
  return "s";
}

std::string metricLabel(const std::string& n) {
  if (n == "d_max") return "d_max";
  if (n == "area") return "Delta_A";
  if (n == "d_lat_max") return "lateral d_max";
  if (n == "dxd_max") return "|dxdot|_max";
  if (n == "delta_max") return "|delta|_max";
  if (n == "cycle_time") return "cycle time";
  if (n == "overshoot") return "end-point overshoot";
  return "time in saturation";
}

MetricsAccumulator::MetricsAccumulator(const Trajectory& traj, double tol)
    : traj_(&traj),
      tol_(tol),
      partLastOutside_(traj.parts(), -1.0),
      partAreaSigned_(traj.parts(), 0.0) {
  m_.parts.resize(traj.parts());
  if (!traj.segments().empty()) finalPoint_ = traj.segments().back().p1;
  for (int p = 0; p < traj.parts(); ++p) {
    const Trajectory::Segment& g = traj.partPath(p);
    partMotionIndex_.push_back(static_cast<int>(&g - traj.segments().data()));
    if (g.kind == SegmentType::Arc) {
      const double th = g.theta0 + g.dtheta;
      partEndTangent_.push_back(Vec2(-std::sin(th), std::cos(th)) * (g.dtheta >= 0 ? 1.0 : -1.0));
    } else {
      partEndTangent_.push_back((g.p1 - g.p0).normalized());
    }
  }
  partArmed_.assign(traj.parts(), 0);
}

bool MetricsAccumulator::pastMiddle(int part, int segment, const Vec2& xref) const {
  if (segment > partMotionIndex_[part]) return true;  // the rest after the motion
  if (segment < partMotionIndex_[part]) return false;
  const Trajectory::Segment& g = traj_->partPath(part);
  if (g.kind == SegmentType::Line) {
    const Vec2 d = g.p1 - g.p0;
    return (xref - g.p0).dot(d) >= 0.5 * d.squaredNorm();
  }
  if (std::abs(g.dtheta) >= 2 * std::numbers::pi) return false;  // ambiguous: after the motion
  const double sgn = g.dtheta >= 0 ? 1.0 : -1.0;
  double off = sgn * (std::atan2(xref.y() - g.center.y(), xref.x() - g.center.x()) - g.theta0);
  off = std::remainder(off, 2 * std::numbers::pi);
  if (off < 0) off += 2 * std::numbers::pi;
  return off >= 0.5 * std::abs(g.dtheta);
}

void MetricsAccumulator::add(const Trace::Row& r) {
  add(r, traj_->project(static_cast<int>(r[kPart]), Vec2(r[kX], r[kY])));
}

void MetricsAccumulator::add(const Trace::Row& r, const PathProjection& pp) {
  add(Sample{.t = r[kT],
             .part = static_cast<int>(r[kPart]),
             .segment = static_cast<int>(r[kSegment]),
             .x_ref = Vec2(r[kXref], r[kYref]),
             .x = Vec2(r[kX], r[kY]),
             .xd = Vec2(r[kVx], r[kVy]),
             .xd_ref = Vec2(r[kVxRef], r[kVyRef]),
             .u = Vec2(r[kUx], r[kUy]),
             .v = Vec2(r[kVxSat], r[kVySat]),
             .u_max = Vec2(r[kUmaxX], r[kUmaxY])},
      pp);
}

void MetricsAccumulator::add(const Sample& s, const PathProjection& pp) {
  const int part = s.part;
  const double t = s.t;
  if (rows_ == 1) Ts_ = t - t0_;
  // The previous row's saturation is held until this row (dtFwd of the pass over a trace).
  if (rows_ > 0 && prevSaturated_) m_.t_sat += t - tPrev_;
  const Vec2& x = s.x;
  const Vec2& xd = s.xd;
  PartMetrics& pm = m_.parts[part];
  pm.d_max = std::max(pm.d_max, pp.dist);
  pm.d_lat_max = std::max(pm.d_lat_max, pp.dist_extended);
  if (!partArmed_[part]) partArmed_[part] = pastMiddle(part, s.segment, s.x_ref);
  if (partArmed_[part])
    pm.overshoot =
        std::max(pm.overshoot, (x - traj_->partPath(part).p1).dot(partEndTangent_[part]));
  // Delta_A (section V): |integral of dist(x, x*_traj) xdot^T xdot_proj/|xdot_proj| dt| per
  // part; xdot_proj is along the tangent, so the integrand is dist* |xdot . t|.
  const double integrand = pp.dist_extended * std::abs(xd.dot(pp.tangent));
  // The rows' own spacing: a trace with gaps (lost telemetry rows) or a changed decimation
  // integrates correctly; a simulated trace has dt = Ts throughout.
  if (part == prevPart_) partAreaSigned_[part] += 0.5 * (integrand + prevIntegrand_) * (t - tPrev_);
  prevIntegrand_ = integrand;
  prevPart_ = part;
  m_.dxd_max = std::max(m_.dxd_max, std::hypot(s.xd_ref.x() - xd.x(), s.xd_ref.y() - xd.y()));
  m_.delta_max = std::max(m_.delta_max, std::hypot(s.v.x() - s.u.x(), s.v.y() - s.u.y()));
  m_.u_max_abs = std::max({m_.u_max_abs, std::abs(s.u.x()), std::abs(s.u.y())});
  prevSaturated_ = std::abs(s.u.x()) > s.u_max.x() || std::abs(s.u.y()) > s.u_max.y();
  if ((x - finalPoint_).norm() > tol_) lastOutside_ = t;
  if ((x - traj_->partPath(part).p1).norm() > tol_) partLastOutside_[part] = t;
  if (rows_ == 0) t0_ = t;
  tPrev_ = t;
  ++rows_;
}

Metrics MetricsAccumulator::result() const {
  Metrics m = m_;
  if (rows_ == 0) return m;
  const Trajectory& traj = *traj_;
  const double Ts = rows_ > 1 ? Ts_ : 0.0;
  if (prevSaturated_) m.t_sat += Ts;  // the last row, held for one period
  for (int p = 0; p < traj.parts(); ++p) {
    PartMetrics& pm = m.parts[p];
    pm.area = std::abs(partAreaSigned_[p]);
    m.d_max = std::max(m.d_max, pm.d_max);
    m.d_lat_max = std::max(m.d_lat_max, pm.d_lat_max);
    m.overshoot = std::max(m.overshoot, pm.overshoot);
    m.area += pm.area;
    // Settled within the part: the last sample outside the tolerance is before the part ends.
    const double partEnd = p + 1 < traj.parts() ? traj.partStart(p + 1) : tPrev_;
    if (partLastOutside_[p] + Ts < partEnd - 0.5 * Ts)
      pm.settle_time = partLastOutside_[p] + Ts - traj.partStart(p);
  }
  const double tEnd = tPrev_;
  if (lastOutside_ + Ts < tEnd - 0.5 * Ts) m.cycle_time = lastOutside_ + Ts;
  return m;
}

Metrics computeMetrics(const Trace& tr, const Trajectory& traj, double tol) {
  MetricsAccumulator acc(traj, tol);
  for (const Trace::Row& r : tr.rows) acc.add(r);
  return acc.result();
}

std::array<double, 2> axisSaturationTime(const Trace& tr, double Ts) {
  std::array<long, 2> rows{0, 0};
  for (const Trace::Row& r : tr.rows) {
    if (std::abs(r[kUx]) > r[kUmaxX]) ++rows[0];
    if (std::abs(r[kUy]) > r[kUmaxY]) ++rows[1];
  }
  return {static_cast<double>(rows[0]) * Ts, static_cast<double>(rows[1]) * Ts};
}

nlohmann::json toJson(const Metrics& m) {
  const auto val = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json parts = nlohmann::json::array();
  for (const PartMetrics& p : m.parts)
    parts.push_back({{"d_max", p.d_max},
                     {"area", p.area},
                     {"d_lat_max", p.d_lat_max},
                     {"overshoot", p.overshoot},
                     {"settle_time", val(p.settle_time)}});
  nlohmann::json j{{"diverged", m.diverged},
                   {"d_max", m.d_max},
                   {"area", m.area},
                   {"d_lat_max", m.d_lat_max},
                   {"dxd_max", m.dxd_max},
                   {"delta_max", m.delta_max},
                   {"u_peak", m.u_max_abs},
                   {"cycle_time", val(m.cycle_time)},
                   {"t_sat", m.t_sat},
                   {"overshoot", m.overshoot},
                   {"parts", parts},
                   {"units",
                    {{"d_max", "m"},
                     {"area", "m^2"},
                     {"d_lat_max", "m"},
                     {"dxd_max", "m/s"},
                     {"delta_max", "m/s^2"},
                     {"u_peak", "m/s^2"},
                     {"cycle_time", "s"},
                     {"t_sat", "s"},
                     {"overshoot", "m"}}}};
  if (m.diverged) {
    // A diverged run is reported as diverged at time t, never as numbers.
    return {{"diverged", true}, {"t_diverged", m.t_diverged}, {"reason", m.reason}};
  }
  return j;
}

}  // namespace fivebar
