#include "core/control/governor.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace fivebar {
namespace {

/// The sddot interval [lo, hi] that keeps |a_i z + v_i w| <= U_i and |w| <= W at z; false when
/// it is empty (z above the velocity limit curve).
bool sddotRange(const Vec2& a, const Vec2& v, const Vec2& U, double W, double z, double& lo,
                double& hi) {
  lo = -W;
  hi = W;
  for (int i = 0; i < 2; ++i) {
    if (v[i] != 0) {
      double l = (-U[i] - a[i] * z) / v[i], r = (U[i] - a[i] * z) / v[i];
      if (l > r) std::swap(l, r);
      lo = std::max(lo, l);
      hi = std::min(hi, r);
    } else if (std::abs(a[i]) * z > U[i]) {
      return false;
    }
  }
  return lo <= hi;
}

/// The largest z in [0, zcap] with pred(z) (pred(0) holds, the set is an interval).
template <class Pred>
double largest(double zcap, const Pred& pred) {
  if (pred(zcap)) return zcap;
  double a = 0, b = zcap;
  for (int it = 0; it < 60; ++it) {
    const double m = 0.5 * (a + b);
    (pred(m) ? a : b) = m;
  }
  return a;
}

/// The largest max_i |x''_i| / u_max,i of a segment's nominal reference (1001 points).
double segmentPeak(const Trajectory& traj, const Trajectory::Segment& g, const Vec2& u_max) {
  double peak = 0;
  std::size_t cursor = 0;
  for (int k = 0; k <= 1000; ++k) {
    const Vec2 a = traj.eval(g.t0 + g.T * k / 1000.0, cursor).xdd;
    peak = std::max({peak, std::abs(a.x()) / u_max.x(), std::abs(a.y()) / u_max.y()});
  }
  return peak;
}

}  // namespace

double SpeedProfile::traversalTime() const {
  double T = 0;
  for (std::size_t k = 0; k + 1 < z.size(); ++k)
    T += 2 * h / (std::sqrt(z[k]) + std::sqrt(z[k + 1]));  // z linear in the cell: exact
  return T;
}

SpeedProfile feasibleSpeedProfile(const Trajectory& traj, const Vec2& U, double W, double h,
                                  double zmin, double zcap,
                                  const std::function<bool(const Trajectory::Segment&)>& only) {
  SpeedProfile p;
  const double D = traj.duration();
  p.h = std::max(h, D / 2e6);
  const auto N = static_cast<std::size_t>(std::ceil(D / p.h - 1e-9));
  std::vector<Vec2> a(N + 1), v(N + 1);
  std::vector<double> cap(N + 1), zb(N + 1);
  std::vector<Vec2> box(N + 1);
  // Whether the box applies, once per segment (`only` may be costly: the governor's samples
  // the segment's whole reference).
  std::vector<signed char> boxed(traj.segments().size(), -1);
  std::size_t cursor = 0;
  for (std::size_t k = 0; k <= N; ++k) {
    const Reference r = traj.eval(std::min(static_cast<double>(k) * p.h, D), cursor);
    a[k] = r.xdd;
    v[k] = r.xd;
    const auto seg = static_cast<std::size_t>(r.segment);
    const Trajectory::Segment& g = traj.segments()[seg];
    cap[k] = g.kind == SegmentType::Rest ? std::min(zcap, 1.0) : zcap;
    if (boxed[seg] < 0) boxed[seg] = !only || only(g) ? 1 : 0;
    box[k] = boxed[seg] ? U : Vec2::Constant(std::numeric_limits<double>::infinity());
  }
  double lo = 0, hi = 0;
  // The velocity limit curve, then the backward pass: the largest z_k from which the most
  // braking that is admissible at k reaches z_{k+1} (z_{k+1} = z_k + 2 h w_k, dz/dtau = 2 sddot).
  for (std::size_t k = N + 1; k-- > 0;) {
    const double zk = largest(cap[k], [&](double z) {
      if (!sddotRange(a[k], v[k], box[k], W, z, lo, hi)) return false;
      return k == N || z + 2 * p.h * lo <= zb[k + 1];
    });
    zb[k] = std::max(zk, zmin);
  }
  // The forward pass: the most acceleration admissible at k, below the backward curve.
  p.z.assign(N + 1, 0);
  p.z[0] = zb[0];
  for (std::size_t k = 0; k < N; ++k) {
    // The most sddot admissible at z_k (negative where z_k is on the braking curve).
    double up = 0;
    if (sddotRange(a[k], v[k], box[k], W, p.z[k], lo, hi)) up = hi;
    const double next = std::isfinite(up) ? p.z[k] + 2 * p.h * up : zb[k + 1];
    p.z[k + 1] = std::max(std::min(zb[k + 1], next), zmin);
  }
  return p;
}

Governor::Governor(const GovernorParams& g, const Trajectory& traj, const Vec2& u_max, double Ts)
    : g_(g), traj_(&traj), Ts_(Ts) {
  if (g_.method == GovernorMethod::Lookahead) {
    // Only the motions whose nominal reference leaves the u_max box are governed; the others
    // keep their timing (and a run where no motion leaves the box, its every bit).
    const auto overloaded = [&traj, u_max](const Trajectory::Segment& seg) {
      return seg.kind != SegmentType::Rest && segmentPeak(traj, seg, u_max) > 1;
    };
    profile_ = feasibleSpeedProfile(traj, (1 - g_.reserve) * u_max, g_.sddot_max, Ts,
                                    g_.sdot_min * g_.sdot_min, 1.0, overloaded);
    profileAt(0, sdot_, sddot_);
  }
}

void Governor::profileAt(double tau, double& sdot, double& sddot) const {
  const std::vector<double>& z = profile_.z;
  const double h = profile_.h;
  const double cell = std::clamp(tau / h, 0.0, static_cast<double>(z.size() - 1));
  const auto k = std::min(static_cast<std::size_t>(cell), z.size() - 1);
  if (k + 1 >= z.size()) {
    sdot = std::sqrt(z.back());
    sddot = 0;
    return;
  }
  const double dz = z[k + 1] - z[k];
  sdot = std::sqrt(z[k] + (cell - static_cast<double>(k)) * dz);
  sddot = dz / (2 * h);  // d sdot / dt = (dz / dtau) / 2
}

Reference Governor::reference(double t, std::size_t& cursor) const {
  Reference r = traj_->eval(tau(t), cursor);
  if (sdot_ == 1 && sddot_ == 0) return r;  // the nominal reference, bit for bit
  const Vec2 xd = r.xd;                     // x'(tau)
  r.xd = xd * sdot_;
  r.xdd = r.xdd * (sdot_ * sdot_) + xd * sddot_;
  return r;
}

void Governor::update(double t, const Vec2& u, const Vec2& u_max, double error) {
  const double W = g_.sddot_max, smin = g_.sdot_min;
  if (g_.method == GovernorMethod::Lookahead) {
    // tau_{n+1} = tau_n + Ts sdot + Ts^2 sddot / 2 (exact for the cell's constant sddot).
    const double step = Ts_ * sdot_ + 0.5 * Ts_ * Ts_ * sddot_;
    lag_ += Ts_ - step;
    profileAt(tau(t + Ts_), sdot_, sddot_);
    return;
  }
  double depth = -1;
  for (int i = 0; i < 2; ++i) depth = std::max(depth, std::abs(u[i]) / u_max[i] - 1);
  const bool saturated = depth > 0;
  if (saturated) engaged_ = true;
  double target = 1;
  if (engaged_)
    target = std::clamp(
        1 - g_.gain_sat * std::max(0.0, depth) - g_.gain_err * std::max(0.0, error - g_.error_free),
        smin, 1.0);
  const double rate = std::clamp((target - sdot_) / Ts_, -W, W);
  const double next = std::clamp(sdot_ + rate * Ts_, smin, 1.0);
  lag_ += Ts_ * (1 - 0.5 * (sdot_ + next));
  sddot_ = (next - sdot_) / Ts_;
  sdot_ = next;
  if (sdot_ == 1 && !saturated) {
    engaged_ = false;
    sddot_ = 0;
  }
}

}  // namespace fivebar
