#pragma once
// The loop around the saturation of one anti-windup mode, as transfer functions evaluable at
// s = jw (continuous) and at z = e^{jwTs} (the sampled loop), in the GLAWC form of eq. (13c):
//
//   utilde = K_P (e + K_A (v - utilde)),   u = K_D v + (1 - K_D) utilde,   v = sat(u),
//   K_P = K_vel (eq. 11), S = T = 1, e the velocity-loop error.
//
// With e = -G' v + (exogenous: references, feed-forward), eliminating utilde gives
// u = L v + ... with
//
//   L = 1 - (1 - K_D)(1 + K_P K_A)^-1 (1 + K_P G'),   P = 1 - L,   H_delta = G_P / P_vel  (13c,
//   13d)
//
// and two views of the plant G' seen from the controller:
//   velocity: G' = G_P (y = xdot = G_P v, the paper's Fig. 6),
//   full:     G' = G_P + K_pos G_P / s (the position loop closed as well: the velocity command
//             r = K_pos (x_ref - x), x = y/s, so e = -(G_P + K_pos G_P / s) v + exogenous).
// The full view of the linear controller is L = -K_vel G_P (1 + K_pos/s); with the anti-windup
// filter, L_full = L_vel - P K_pos T_vel / s, T_vel = K_vel G_P / (1 + K_vel G_P).
//
// Modes (core/control/anti_windup.hpp):
//   linear, saturated  K_A = K_D = 0: L = -K_P G'.
//   awcs, awca         the design of eq. (14): K_A of AxisDesign with K_D = 0 (the realization
//                      the controller runs), or K_A = 0 with K_D (realization "KD"); both give
//                      the same L. awca adds the MIMO form of eq. (19):
//                      L_v,k = I L + E_k (1 - L), E_k = Gamma e_k e_k^T, eigenvalues L (eq. 20).
//   backcalc, vector   back-calculation as the controller codes it: the tracking term
//                      (v - u)/T_t enters the PI's integrator, so K_P K_A = 1/(T_t s)
//                      (sampled: the discrete integrator over T_t), K_D = 0, exactly:
//                      L = 1 - (1 + K_P G') T_t s / (T_t s + 1). vector uses the same loop around
//                      a direction-preserving saturation; for an oscillation along a fixed
//                      direction that is the saturation of the dominant component (eq. 15).
//   clamping           the PI integrator is switched off while saturated: not a linear loop
//                      around the saturation. Its locus is the linear controller's (the loop
//                      while the clamp is open); harmonic balance is not applicable.
//
// Sampled loop: K_vel, K_A (or K_D), K_pos discretized as the controller does (discretize(),
// Tustin by default), G_P and G_P/s by zero-order hold (the plant is continuous, the command held
// over each sample Ts, the measurements sampled), evaluated at z = e^{jwTs}.

#include <array>
#include <string>

#include <Eigen/Dense>

#include "core/analysis/numerics.hpp"
#include "core/control/design.hpp"
#include "core/params/param_set.hpp"

namespace fivebar::analysis {

enum class View { Velocity, Full };
const char* viewName(View v);

/// The point of evaluation for a frequency w: s = jw, z^-1 = e^{-jwTs}.
struct EvalPoint {
  cplx s, zi;
  EvalPoint(double w, double Ts)
      : s(0.0, w), zi(Ts > 0 ? std::polar(1.0, -w * Ts) : cplx(1.0, 0.0)) {}
};

/// A transfer function that is either continuous (evaluated at s = jw) or discrete (at
/// z = e^{jwTs}).
struct Filter {
  Tf c;
  DiscreteTf d;
  bool sampled = false;
  cplx at(const EvalPoint& p) const { return sampled ? dtfAt(d, p.zi) : tfAt(c, p.s); }
  cplx at(double w) const { return at(EvalPoint(w, d.Ts)); }
};

/// The pieces of the loop at one frequency.
struct LoopPoint {
  cplx Kvel, KPKA, KD, Gv, Gx, Kpos;
};

/// The loop's plant: the linearized axis of eq. (10) with the drives' inverter delay
/// (plant.T_el), G_P = 1/((T_el s + 1) s) and G_P/s; sampled: by zero-order hold.
struct PlantFilters {
  Filter Gv, Gx;
  PlantFilters(const ParamSet& p, bool sampled);
};

/// The loop of one mode; see the header comment.
class ModeLoop {
 public:
  enum class Structure { Linear, Glawc, BackCalc, Clamping };
  /// mode: one of allModes(); realization: "KA" (K_D = 0, as the controller) or "KD" (K_A = 0).
  /// Throws ParamError for an unknown mode or realization.
  ModeLoop(const ParamSet& p, AwMode mode, bool sampled, const std::string& realization = "KA");
  /// The same with the plant's filters given (they must be of p and `sampled`).
  ModeLoop(const ParamSet& p, AwMode mode, bool sampled, const std::string& realization,
           const PlantFilters& plant);

  AwMode mode() const { return mode_; }
  bool sampled() const { return sampled_; }
  /// False for clamping: no LTI loop around the saturation.
  bool lti() const { return structure_ != Structure::Clamping; }
  double Ts() const { return Ts_; }

  LoopPoint at(double w) const;
  /// L of the view at w (eq. 13c with G' of the view); minusL = -L, the locus of Fig. 6.
  cplx L(double w, View v) const { return L(at(w), v); }
  cplx minusL(double w, View v) const { return -L(at(w), v); }
  /// P = 1 - L of the view (eq. 13d); H_delta = G_P / P_velocity (eq. 13c).
  cplx P(double w, View v) const { return 1.0 - L(w, v); }
  cplx Hdelta(double w) const;
  /// awca, eq. (19): L_v,k = I L + E_k (1 - L) for the saturated axis k, E_k = Gamma e_k e_k^T.
  Eigen::Matrix2cd Lk(double w, View v, const Mat2& Gamma, int k) const;

  static cplx L(const LoopPoint& q, View v);

  // The filters in use (continuous or discrete as sampled()).
  const Filter& Kvel() const { return kvel_; }
  const Filter& Kpos() const { return kpos_; }
  const Filter& Gv() const { return gv_; }
  const Filter& Gx() const { return gx_; }

 private:
  AwMode mode_;
  bool sampled_;
  Structure structure_ = Structure::Linear;
  bool useKD_ = false;
  double Ts_ = 0;
  Filter kvel_, ka_, kd_, kpos_, gv_, gx_;
  Filter kpka_;  ///< backcalc: K_P K_A = 1/(T_t s) as one filter
};

/// E_k = Gamma e_k e_k^T: the k-th column of Gamma, zeros elsewhere (eq. 19, 25).
Mat2 Ek(const Mat2& Gamma, int k);
/// Gamma of eq. (18) for a direction of motion (unit or not): gamma(i,j) = dir_i / dir_j
/// (i != j), 0 on the diagonal and where dir_j = 0, clipped to +-gamma_max (gammaFromDirection).
Mat2 gammaMatrix(const Vec2& direction, double gamma_max);
/// The saturated axis k for a direction: the dominant component (it saturates first).
int dominantAxis(const Vec2& direction);
/// Eigenvalues of a 2x2 complex matrix (closed form, exact for the triangular L_v,k).
std::array<cplx, 2> eigenvalues2(const Eigen::Matrix2cd& M);

}  // namespace fivebar::analysis
