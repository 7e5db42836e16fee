#pragma once
// The velocity loop with its anti-windup strategy (paper section III-B, IV): K_vel (eq. 11),
// the saturation, and the compensation, per Cartesian axis or coupled (awca). Strategies are
// interchangeable behind VelocityLoop, selected by name:
//   linear     no saturation (the reference run)
//   saturated  the linear controller with saturation, no compensation
//   awcs       single-axis GLAWC, eq. (13), (14), on each axis
//   awca       multi-axis GLAWC, eq. (18), (19), (25), gain-scheduled on the saturated axis k
//   clamping   conditional integration of the PI
//   backcalc   back-calculation with tracking time constant T_t
//   vector     direction-preserving scaling of the whole u vector, with back-calculation
// The algebraic loop u = f(sat(u)) is solved exactly every sample.

#include <memory>
#include <string>

#include "core/control/design.hpp"
#include "core/control/transfer_function.hpp"
#include "core/params/param_set.hpp"

namespace fivebar {

struct VelocityLoopInput {
  Vec2 e = Vec2::Zero();       ///< velocity-loop error (velocity command - measured velocity)
  Vec2 a_ff = Vec2::Zero();    ///< acceleration feed-forward xddot_ref (m/s^2)
  Vec2 u_max = Vec2::Zero();   ///< saturation bounds (m/s^2)
  Vec2 xd_ref = Vec2::Zero();  ///< reference velocity (for Gamma, eq. 18)
};

struct VelocityLoopOutput {
  Vec2 u = Vec2::Zero();      ///< actuating variable into the saturation
  Vec2 v = Vec2::Zero();      ///< out of the saturation (what the linearization applies)
  int k = -1;                 ///< awca: the axis the schedule uses (eq. 19, 25), else -1
  Vec2 gamma = Vec2::Zero();  ///< awca: (gamma(1,0), gamma(0,1)) in use
};

class VelocityLoop {
 public:
  virtual ~VelocityLoop() = default;
  virtual std::string name() const = 0;
  virtual VelocityLoopOutput step(const VelocityLoopInput& in) = 0;
  virtual void reset() = 0;
};

/// Discretizes a continuous filter at Ts (Tustin, or backward Euler s = (1 - z^-1)/Ts).
DiscreteTf discretize(const Tf& g, double Ts, Discretization method);

/// Builds the strategy `mode`.
std::unique_ptr<VelocityLoop> makeVelocityLoop(AwMode mode, const AxisDesign& design,
                                               const AntiWindupParams& aw, double Ts,
                                               Discretization discretization);

/// The scalar algebraic loop u = r + l0 sat(u), 0 <= l0 < 1: unique solution (eq. 13b with
/// L_v's direct feedthrough l0 = L_v(inf)).
double solveScalarLoop(double r, double l0, double umax);

/// Gamma of eq. (18) for the saturated axis k: gamma(i,k) = xdot_i,ref / xdot_k,ref, from the
/// given direction of motion (unit or zero), clipped to +-gamma_max; 0 where the direction has
/// no component along k.
double gammaFromDirection(const Vec2& dir, int i, int k, double gamma_max);

}  // namespace fivebar
