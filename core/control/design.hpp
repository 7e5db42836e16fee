#pragma once
// The linear design of one Cartesian axis after exact linearization (eq. 9-14):
// cascade parameters from the damping D (eq. 12) and the single-axis anti-windup filter
// realizing P = (T2 s + 1)/(T1 s) (eq. 14) through K_A (eq. 13c, 13d), see
// ../shared/design/anti-windup.md.

#include "core/control/transfer_function.hpp"

namespace fivebar {

/// eq. (12): cascade parameters optimized for the disturbance step response, from D and T_el.
struct CascadeDesign {
  double V1 = 0;   ///< velocity PI gain (1/s)
  double T_I = 0;  ///< velocity PI reset time (s)
  double V2 = 0;   ///< position PTD gain (1/s)
  double T_R = 0;  ///< position PTD lead time (s)
  double T_L = 0;  ///< position PTD lag time (s)
  static CascadeDesign fromDamping(double D, double T_el);
};

/// The whole single-axis design: plant model, cascade, anti-windup filter.
struct AxisDesign {
  double T_el = 1e-3;  ///< inverter delay assumed by the controller (eq. 10)
  CascadeDesign c;
  double T1 = 7e-3, T2 = 1.75e-3;  ///< eq. (14), 0 < T2 < T1

  AxisDesign() = default;
  AxisDesign(double D, double T_el_, double T1_, double T2_);

  // ---- transfer functions (continuous) ----
  Tf Gp() const;    ///< G_P = 1/((T_el s + 1) s), from u to the velocity (eq. 10)
  Tf Kvel() const;  ///< K_vel = V1 (T_I s + 1)/(T_I s)  (eq. 11)
  Tf Kpos() const;  ///< K_pos = V2 (T_R s + 1)/(T_L s + 1)  (eq. 11)
  /// K_A realizing eq. (14) with K_D = 0: K_A = (1/R - 1)/K_P, R = P/(1 + K_P G_P). Worked out:
  /// K_A = N(s)/(V1 (T_el s + 1)(T2 s + 1)(T_I s + 1)), N(s) = T1 V1 + T_I (T1 V1 - 1) s +
  ///       T_I (T1 - T_el - T2) s^2 + T_I T_el (T1 - T2) s^3.
  Tf KA() const;
  /// The alternative realization with K_A = 0: K_D = 1 - R.
  Tf KD() const;
  Tf P() const;         ///< eq. (14): (T2 s + 1)/(T1 s)
  Tf Hdelta() const;    ///< eq. (14): T1/((T_el s + 1)(T2 s + 1))
  Tf Lv() const;        ///< eq. (14): -((T2 - T1) s + 1)/(T1 s)
  Tf LvLinear() const;  ///< K_A = K_D = 0: L_v = -K_P G_P (the plain linear controller)
  /// L_v(infinity) = 1 - T2/T1 (the direct feedthrough of the algebraic loop u = f(sat(u))).
  double LvInf() const { return 1.0 - T2 / T1; }
};

/// The closed forms of eq. (13c) for arbitrary K_P, K_A, K_D, S = T = 1 (SISO), evaluated at s.
struct GlawcResponse {
  cplx Lv, Hdelta, K, P;
};
GlawcResponse glawcAt(cplx s, const Tf& Gp, const Tf& Kp, const Tf& KA, const Tf& KD);

}  // namespace fivebar
