#pragma once
// The path-speed governor (beyond the paper; docs/governor.md): a time scaling of the
// reference's path parameter. The trajectory is evaluated at a governed path time tau(t) with
// tau_dot = sdot in [sdot_min, 1] and |sddot| <= sddot_max; the governed reference is
//   x_ref(tau),  xdot_ref = x'(tau) sdot,  xddot_ref = x''(tau) sdot^2 + x'(tau) sddot
// (x', x'': the nominal velocity and acceleration of the trajectory at tau). sdot is
// continuous and piecewise linear in t, so the reference is C1; xddot_ref is bounded and jumps
// where sddot changes (once per sample at most for online, at the profile's grid cells for
// lookahead).
//
// Methods (GovernorParams::method):
//  - online (a): after each sample the target path speed is
//      sdot* = 1 - gain_sat max(0, depth) - gain_err max(0, |x_ref - x| - error_free),
//    depth = max_i |u_i| / u_max,i - 1 of the controller's last sample; the error term acts
//    only once the loop has saturated (until sdot is back at 1), so that a run that never
//    saturates never leaves sdot = 1. sdot moves to sdot* at |sddot| <= sddot_max.
//  - lookahead (b): before the run, the largest feasible sdot^2 = z(tau) over the whole path
//    under |x''_i z + x'_i sddot| <= (1 - reserve) u_max,i and |sddot| <= sddot_max (eq. 24's
//    box for the decoupled acceleration u = xddot_ref + feedback, minus a reserve for the
//    feedback), by the backward and forward passes of time-optimal path parametrization on a
//    grid of tau; during the run sdot = sqrt(z(tau)) with z linear in each grid cell.
// Transparency: where nothing saturates (online) or the nominal reference is feasible
// everywhere (lookahead), sdot stays exactly 1.0, sddot exactly 0, tau exactly t, and the
// governed reference is the nominal one bit for bit.

#include <cstddef>
#include <functional>
#include <vector>

#include "core/control/trajectory.hpp"
#include "core/params/param_set.hpp"

namespace fivebar {

/// The feasible path-speed profile of lookahead: z = sdot^2 on tau_k = k h, k = 0..N.
struct SpeedProfile {
  double h = 0;
  std::vector<double> z;
  /// The traversal time of the path at this profile: the integral of dtau / sdot.
  double traversalTime() const;
};

/// The profile of a trajectory under the box |x''_i z + x'_i w| <= U_i, |w| <= W (w = sddot),
/// z in [zmin, zcap] on the motions and in [zmin, 1] on the rests, on a grid of step h (the
/// count bounded: h is raised to duration / 2e6). With U = u_max, W = +inf and a large zcap it
/// is the time-optimal parametrization of the path under the u_max box (to the grid's
/// resolution; the rests keep their nominal duration). `only` (if given) picks the segments
/// the box applies to; elsewhere only zcap and W bound z.
SpeedProfile feasibleSpeedProfile(const Trajectory& traj, const Vec2& U, double W, double h,
                                  double zmin, double zcap = 1.0,
                                  const std::function<bool(const Trajectory::Segment&)>& only = {});

class Governor {
 public:
  /// u_max: the static box (saturation.u_max); Ts: the controller's sample time.
  Governor(const GovernorParams& g, const Trajectory& traj, const Vec2& u_max, double Ts);
  /// The governed reference at sample time t (t = n Ts of the run).
  Reference reference(double t, std::size_t& cursor) const;
  /// After the sample at t: the controller's u and u_max and the position error |x_ref - x|;
  /// advances sdot and tau to the next sample.
  void update(double t, const Vec2& u, const Vec2& u_max, double error);
  double sdot() const { return sdot_; }
  double sddot() const { return sddot_; }
  /// The governed path time at t: t - lag (exactly t while sdot has stayed 1).
  double tau(double t) const { return t - lag_; }
  /// Whether tau has ever fallen behind t.
  bool lagging() const { return lag_ != 0; }
  const SpeedProfile& profile() const { return profile_; }

 private:
  GovernorParams g_;
  const Trajectory* traj_;
  double Ts_;
  SpeedProfile profile_;  ///< lookahead only
  double sdot_ = 1, sddot_ = 0, lag_ = 0;
  bool engaged_ = false;  ///< online: the loop has saturated since sdot was last 1
  void profileAt(double tau, double& sdot, double& sddot) const;
};

}  // namespace fivebar
