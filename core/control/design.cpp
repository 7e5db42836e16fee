#include "core/control/design.hpp"

namespace fivebar {

CascadeDesign CascadeDesign::fromDamping(double D, double T_el) {
  // eq. (12)
  const double D2 = D * D;
  CascadeDesign c;
  c.V1 = (5 * D2 + 1) / (16 * D2 * T_el);
  c.T_I = 4 * T_el * (5 * D2 + 1) / (1 + 2 * D2);
  c.V2 = 1 / (4 * T_el * (1 + 2 * D2));
  c.T_R = 4 * T_el;
  c.T_L = c.T_I;
  return c;
}

AxisDesign::AxisDesign(double D, double T_el_, double T1_, double T2_)
    : T_el(T_el_), c(CascadeDesign::fromDamping(D, T_el_)), T1(T1_), T2(T2_) {}

Tf AxisDesign::Gp() const {
  return {Poly{1}, Poly{0, 1, T_el}};
}
Tf AxisDesign::Kvel() const {
  return {Poly{c.V1, c.V1 * c.T_I}, Poly{0, c.T_I}};
}
Tf AxisDesign::Kpos() const {
  return {Poly{c.V2, c.V2 * c.T_R}, Poly{1, c.T_L}};
}

Tf AxisDesign::KA() const {
  const double V1 = c.V1, TI = c.T_I;
  const Poly N{T1 * V1, TI * (T1 * V1 - 1), TI * (T1 - T_el - T2), TI * T_el * (T1 - T2)};
  const Poly D = Poly{1, T_el} * Poly{1, T2} * Poly{1, TI} * V1;
  return {N, D};
}

Tf AxisDesign::KD() const {
  // R = P/(1 + K_P G_P) = (T2 s + 1) T_I s (T_el s + 1) / (T1 (T_I T_el s^3 + T_I s^2 + V1 T_I s +
  // V1))
  const double V1 = c.V1, TI = c.T_I;
  const Poly Rn = Poly{1, T2} * Poly{0, TI} * Poly{1, T_el};
  const Poly Rd = Poly{V1, V1 * TI, TI, TI * T_el} * T1;
  return {Rd - Rn, Rd};  // 1 - R
}

Tf AxisDesign::P() const {
  return {Poly{1, T2}, Poly{0, T1}};
}
Tf AxisDesign::Hdelta() const {
  return {Poly{T1}, Poly{1, T_el} * Poly{1, T2}};
}
Tf AxisDesign::Lv() const {
  return {Poly{-1, -(T2 - T1)}, Poly{0, T1}};
}
Tf AxisDesign::LvLinear() const {
  const Tf l = Kvel() * Gp();
  return {l.num * -1.0, l.den};
}

GlawcResponse glawcAt(cplx s, const Tf& Gp, const Tf& Kp, const Tf& KA, const Tf& KD) {
  // eq. (13c), (13d) with S = T = 1
  const cplx gp = Gp(s), kp = Kp(s), ka = KA(s), kd = KD(s);
  GlawcResponse r;
  r.P = (1.0 - kd) / (1.0 + kp * ka) * (1.0 + kp * gp);
  r.Lv = 1.0 - r.P;
  r.Hdelta = gp / (1.0 + kp * gp) * (1.0 + kp * ka) / (1.0 - kd);
  r.K = (1.0 - kd) / (1.0 + kp * ka) * kp;
  return r;
}

}  // namespace fivebar
