#include "core/control/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/common/error.hpp"

namespace fivebar {
namespace {

constexpr double kPi = std::numbers::pi;

// Normalized motion profiles s(tau), tau in [0, 1], with s, s', s'' zero-acceleration at both
// ends (C^2 against rests).
struct Profile {
  double s, ds, dds;
};
Profile profileAt(bool cycloidal, double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  if (cycloidal) {
    const double w = 2 * kPi;
    return {tau - std::sin(w * tau) / w, 1 - std::cos(w * tau), w * std::sin(w * tau)};
  }
  const double t2 = tau * tau, t3 = t2 * tau;  // quintic (minimum jerk)
  return {t3 * (10 - 15 * tau + 6 * t2), 30 * t2 * (1 - 2 * tau + t2),
          60 * tau * (1 - 3 * tau + 2 * t2)};
}
double profilePeak(ProfileKind p) {
  return p == ProfileKind::Cycloidal ? 2 * kPi : 10 / std::sqrt(3.0);
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

double wrapAngle(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

const std::vector<BuiltinScenario>& builtinScenarios() {
  static const std::vector<BuiltinScenario> b{
      {"paper",
       "the paper's experiment: part 1 along x (0.7 u_max), part 2 diagonal (0.3, 0.15) m "
       "at 1.1x the saturation limit of the dominant axis"},
      {"mild", "as paper, part 2 at 0.8x the saturation limit: nothing saturates"},
      {"severe", "as paper, part 2 at 1.6x the saturation limit"},
      {"diagonal",
       "a 45 deg line (0.15, 0.15) m at 1.6x the saturation limit: both axes saturate at once "
       "(the paper's future work; issue #15)"},
  };
  return b;
}

std::vector<SegmentSpec> builtinScenario(ScenarioKind kind, Vec2* start) {
  // Accelerations are relative to the paper's saturation limit of 25 m/s^2 (defaults.md).
  double overload = 0;
  switch (kind) {
    case ScenarioKind::Paper:
      overload = 1.1;
      break;
    case ScenarioKind::Mild:
      overload = 0.8;
      break;
    case ScenarioKind::Severe:
      overload = 1.6;
      break;
    case ScenarioKind::Diagonal: {
      // Both axes move the same distance with the same profile: |xddot_x| = |xddot_y| peaks at
      // 1.6 u_max together.
      if (start) *start = Vec2(-0.05, 0.25);
      using T = SegmentType;
      const ProfileKind q = ProfileKind::Quintic;
      return {{T::Rest, {}, {}, 0, 0.05, 0, q},
              {T::Line, Vec2(0.10, 0.40), {}, 0, 0, 1.6 * 25.0, q},
              {T::Rest, {}, {}, 0, 0.60, 0, q}};
    }
    case ScenarioKind::Custom:
      throw ParamError("scenario.builtin", "one of paper, mild, severe, diagonal",
                       "\"custom\" (not a built-in scenario)");
  }
  const double umax = 25.0;
  if (start) *start = Vec2(0.10, 0.25);
  std::vector<SegmentSpec> s(5);
  using T = SegmentType;
  const ProfileKind q = ProfileKind::Quintic;
  s[0] = {T::Rest, {}, {}, 0, 0.05, 0, q};
  s[1] = {T::Line, Vec2(-0.15, 0.25), {}, 0, 0, 0.7 * umax, q};
  s[2] = {T::Rest, {}, {}, 0, 0.10, 0, q};
  s[3] = {T::Line, Vec2(0.15, 0.40), {}, 0, 0, overload * umax, q};
  s[4] = {T::Rest, {}, {}, 0, 0.60, 0, q};
  return s;
}

Trajectory Trajectory::build(const Vec2& start, const std::vector<SegmentSpec>& specs,
                             double speed_factor) {
  if (!(speed_factor > 0) || !std::isfinite(speed_factor))
    throw ParamError("scenario.speed_factor", "> 0", num(speed_factor));
  if (specs.empty()) throw ParamError("scenario.segments", "at least one segment", "none");
  Trajectory tr;
  Vec2 p = start;
  double t = 0;
  int part = -1;
  for (size_t i = 0; i < specs.size(); ++i) {
    const SegmentSpec& sp = specs[i];
    const std::string f = "scenario.segments[" + std::to_string(i) + "]";
    Segment g;
    g.kind = sp.type;
    g.profile = sp.profile;
    g.cycloidal = sp.profile == ProfileKind::Cycloidal;
    g.t0 = t;
    g.p0 = p;
    if (sp.type == SegmentType::Rest) {
      if (!(sp.duration > 0) || !std::isfinite(sp.duration))
        throw ParamError(f + ".duration", "> 0 s", num(sp.duration));
      g.T = sp.duration;
      g.p1 = p;
    } else {
      double peakUnit = 0;  // peak |xddot| component for T = 1
      if (sp.type == SegmentType::Line) {
        g.p1 = sp.to;
        const Vec2 d = g.p1 - p;
        if (!(d.norm() > 1e-9))
          throw ParamError(f + ".to", "a point other than the start", "the start point");
        peakUnit = d.cwiseAbs().maxCoeff() * profilePeak(sp.profile);
      } else {
        g.center = sp.center;
        g.radius = (p - sp.center).norm();
        if (!(g.radius > 1e-6))
          throw ParamError(f + ".center", "away from the start point", "the start point");
        if (!(std::abs(sp.angle) > 1e-9) || !std::isfinite(sp.angle))
          throw ParamError(f + ".angle", "nonzero (rad)", num(sp.angle));
        g.theta0 = std::atan2(p.y() - sp.center.y(), p.x() - sp.center.x());
        g.dtheta = sp.angle;
        g.p1 = g.center +
               g.radius * Vec2(std::cos(g.theta0 + g.dtheta), std::sin(g.theta0 + g.dtheta));
        // The peak over 2001 points is needed only to derive the duration from peak_accel.
        const bool needPeak = !(sp.duration > 0 && std::isfinite(sp.duration));
        for (int k = 0; needPeak && k <= 2000; ++k) {
          const Profile pr = profileAt(sp.profile == ProfileKind::Cycloidal, k / 2000.0);
          const double th = g.theta0 + g.dtheta * pr.s, w = g.dtheta * pr.ds,
                       al = g.dtheta * pr.dds;
          const Vec2 a = g.radius * (al * Vec2(-std::sin(th), std::cos(th)) -
                                     w * w * Vec2(std::cos(th), std::sin(th)));
          peakUnit = std::max(peakUnit, a.cwiseAbs().maxCoeff());
        }
      }
      if (sp.duration > 0 && std::isfinite(sp.duration)) {
        g.T = sp.duration / std::sqrt(speed_factor);
      } else if (sp.peak_accel > 0 && std::isfinite(sp.peak_accel)) {
        g.T = std::sqrt(peakUnit / (sp.peak_accel * speed_factor));
      } else {
        throw ParamError(f + ".duration", "> 0 s, or peak_accel > 0 m/s^2",
                         "duration " + num(sp.duration) + ", peak_accel " + num(sp.peak_accel));
      }
      ++part;
      tr.partMotion_.push_back(static_cast<int>(i));
    }
    g.part = std::max(part, 0);
    tr.segs_.push_back(g);
    t += g.T;
    p = g.p1;
  }
  if (tr.partMotion_.empty())
    throw ParamError("scenario.segments", "at least one line or arc", "only rests");
  tr.parts_ = static_cast<int>(tr.partMotion_.size());
  tr.duration_ = t;
  tr.starts_.reserve(tr.segs_.size());
  for (const Segment& g : tr.segs_) tr.starts_.push_back(g.t0);
  return tr;
}

namespace {

struct ScenarioSegments {
  Vec2 start;
  std::vector<SegmentSpec> segments;
  double speed = 1.0;
};

ScenarioSegments scenarioSegments(const ScenarioParams& s) {
  // Reading files is io's job (core/io/param_files: resolveScenarioFile inlines a file).
  if (!s.file.empty())
    throw ParamError("scenario.file", "inlined before the run (io's resolveScenarioFile)",
                     "\"" + s.file + "\"");
  ScenarioSegments r;
  r.speed = s.speed_factor;
  if (s.builtin == ScenarioKind::Custom) {
    r.start = s.start;
    r.segments = s.segments;
  } else {
    r.segments = builtinScenario(s.builtin, &r.start);
  }
  return r;
}

}  // namespace

Trajectory Trajectory::fromScenario(const ScenarioParams& s) {
  const ScenarioSegments sc = scenarioSegments(s);
  return build(sc.start, sc.segments, sc.speed);
}

Trajectory Trajectory::fromScenario(const ScenarioParams& s, const Vec2& from,
                                    double* approachDuration) {
  ScenarioSegments sc = scenarioSegments(s);
  if (approachDuration) *approachDuration = 0;
  if ((from - sc.start).norm() <= 1e-4) return build(sc.start, sc.segments, sc.speed);
  SegmentSpec approach;
  approach.type = SegmentType::Line;
  approach.to = sc.start;
  approach.peak_accel = 1.0;
  sc.segments.insert(sc.segments.begin(), approach);
  Trajectory t = build(from, sc.segments, sc.speed);
  if (approachDuration) *approachDuration = t.segs_.front().T;
  return t;
}

std::size_t Trajectory::locate(double t, std::size_t hint) const {
  // The segment is the last i with !(t < t0_i), or 0: the start times never decrease, so this
  // is upper_bound - 1 (NaN compares false throughout and lands on the last segment).
  const std::size_t n = starts_.size();
  const auto first = starts_.begin();
  if (hint >= n || t < starts_[hint])
    hint = 0;  // behind the cursor: search from the start
  else {
    // Monotone time mostly stays in the segment or steps to the next few.
    for (int k = 0; k < 4; ++k) {
      if (hint + 1 >= n || t < starts_[hint + 1]) return hint;
      ++hint;
    }
  }
  const auto it = std::upper_bound(first + static_cast<std::ptrdiff_t>(hint), starts_.end(), t);
  return it == first ? 0 : static_cast<std::size_t>(it - first) - 1;
}

Reference Trajectory::eval(double t) const {
  return evalSegment(locate(t, 0), t);
}

Reference Trajectory::eval(double t, std::size_t& cursor) const {
  cursor = locate(t, cursor);
  return evalSegment(cursor, t);
}

Reference Trajectory::evalSegment(std::size_t i, double t) const {
  Reference r;
  const Segment& g = segs_[i];
  r.segment = static_cast<int>(i);
  r.part = g.part;
  if (g.kind == Segment::Kind::Rest) {
    r.x = g.p1;
    return r;
  }
  const double tau = (t - g.t0) / g.T;
  if (tau >= 1.0) {
    r.x = g.p1;
    return r;
  }
  const Profile pr = profileAt(g.cycloidal, tau);
  if (g.kind == Segment::Kind::Line) {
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

PathProjection Trajectory::project(int part, const Vec2& x) const {
  const Segment& g = partPath(part);
  PathProjection pp;
  if (g.kind == Segment::Kind::Line) {
    const Vec2 d = g.p1 - g.p0;
    const double L2 = d.squaredNorm();
    const double s = (x - g.p0).dot(d) / L2;
    pp.tangent = d / std::sqrt(L2);
    pp.dist_extended = (x - (g.p0 + s * d)).norm();
    pp.dist = (x - (g.p0 + std::clamp(s, 0.0, 1.0) * d)).norm();
  } else {
    const Vec2 rel = x - g.center;
    const double rho = rel.norm();
    const double th = std::atan2(rel.y(), rel.x());
    pp.dist_extended = std::abs(rho - g.radius);
    pp.tangent = Vec2(-std::sin(th), std::cos(th)) * (g.dtheta >= 0 ? 1.0 : -1.0);
    // Inside the swept angle: radial distance; outside: the nearer end point.
    const double off = wrapAngle(th - g.theta0) * (g.dtheta >= 0 ? 1.0 : -1.0);
    const double offPos = off < 0 ? off + 2 * kPi : off;
    if (offPos <= std::abs(g.dtheta) || std::abs(g.dtheta) >= 2 * kPi)
      pp.dist = pp.dist_extended;
    else
      pp.dist = std::min((x - g.p0).norm(), (x - g.p1).norm());
  }
  return pp;
}

void Trajectory::check(const FiveBar& robot) const {
  std::size_t cursor = 0;
  for (size_t i = 0; i < segs_.size(); ++i) {
    const Segment& g = segs_[i];
    const int n = g.kind == SegmentType::Rest ? 1 : 400;
    for (int k = 0; k <= n; ++k) {
      const Reference r = eval(g.t0 + g.T * k / n, cursor);
      std::string why;
      if (!robot.poseOk(r.x, &why)) {
        std::ostringstream s;
        s << "scenario.segments[" << i << "] (" << name(g.kind) << ")";
        throw ParamError(s.str(), "a path inside the workspace, clear of singular poses",
                         "the point (" + num(r.x.x()) + ", " + num(r.x.y()) + ") m", why);
      }
    }
  }
}

double Trajectory::peakAcceleration() const {
  double peak = 0;
  std::size_t cursor = 0;
  for (const Segment& g : segs_) {
    if (g.kind == SegmentType::Rest) continue;
    for (int k = 0; k <= 500; ++k)
      peak = std::max(peak, eval(g.t0 + g.T * k / 500.0, cursor).xdd.cwiseAbs().maxCoeff());
  }
  return peak;
}

}  // namespace fivebar
