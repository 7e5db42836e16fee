#include "core/analysis/loop.hpp"

#include <cmath>

#include "core/common/error.hpp"
#include "core/control/anti_windup.hpp"

namespace fivebar::analysis {

const char* viewName(View v) {
  return v == View::Velocity ? "velocity" : "full";
}

PlantFilters::PlantFilters(const ParamSet& p, bool sampled) {
  const double Tel = p.plant.T_el, Ts = p.controller.Ts;
  Gv.c = Tf{Poly{1.0}, Poly{0.0, 1.0, Tel}};       // G_P = 1/((T_el s + 1) s), eq. (10)
  Gx.c = Tf{Poly{1.0}, Poly{0.0, 0.0, 1.0, Tel}};  // G_P / s: from u to the position
  Gv.sampled = Gx.sampled = sampled;
  if (sampled) {
    Gv.d = zoh(Gv.c, Ts);
    Gx.d = zoh(Gx.c, Ts);
  }
}

ModeLoop::ModeLoop(const ParamSet& p, AwMode mode, bool sampled, const std::string& realization)
    : ModeLoop(p, mode, sampled, realization, PlantFilters(p, sampled)) {}

ModeLoop::ModeLoop(const ParamSet& p, AwMode mode, bool sampled, const std::string& realization,
                   const PlantFilters& plant)
    : mode_(mode), sampled_(sampled), Ts_(p.controller.Ts) {
  switch (mode) {
    case AwMode::Linear:
    case AwMode::Saturated:
      structure_ = Structure::Linear;
      break;
    case AwMode::Awcs:
    case AwMode::Awca:
      structure_ = Structure::Glawc;
      break;
    case AwMode::Backcalc:
    case AwMode::Vector:
      structure_ = Structure::BackCalc;
      break;
    case AwMode::Clamping:
      structure_ = Structure::Clamping;
      break;
  }
  if (realization != "KA" && realization != "KD")
    throw ParamError("analysis realization", "KA (K_D = 0) or KD (K_A = 0)",
                     "\"" + realization + "\"");
  useKD_ = realization == "KD";

  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  const Tf integrator{Poly{1.0}, Poly{0.0, p.anti_windup.T_t}};  // backcalc: K_P K_A = 1/(T_t s)
  const Discretization disc = p.controller.discretization;
  // The controller's filters, discretized as the controller does (discretize()).
  const auto make = [&](const Tf& g) {
    Filter f;
    f.c = g;
    f.sampled = sampled;
    if (sampled) f.d = discretize(g, Ts_, disc);
    return f;
  };
  kvel_ = make(d.Kvel());
  kpos_ = make(d.Kpos());
  gv_ = plant.Gv;
  gx_ = plant.Gx;
  if (structure_ == Structure::Glawc) {
    if (useKD_)
      kd_ = make(d.KD());
    else
      ka_ = make(d.KA());
  }
  if (structure_ == Structure::BackCalc) kpka_ = make(integrator);
}

LoopPoint ModeLoop::at(double w) const {
  const EvalPoint e(w, sampled_ ? Ts_ : 0.0);
  LoopPoint q;
  q.Kvel = kvel_.at(e);
  q.Kpos = kpos_.at(e);
  q.Gv = gv_.at(e);
  q.Gx = gx_.at(e);
  q.KPKA = 0.0;
  q.KD = 0.0;
  if (structure_ == Structure::Glawc) {
    if (useKD_)
      q.KD = kd_.at(e);
    else
      q.KPKA = q.Kvel * ka_.at(e);
  } else if (structure_ == Structure::BackCalc) {
    q.KPKA = kpka_.at(e);
  }
  return q;
}

cplx ModeLoop::L(const LoopPoint& q, View v) {
  // eq. (13c) with S = 1 and the view's plant G'.
  const cplx Gp = v == View::Velocity ? q.Gv : q.Gv + q.Kpos * q.Gx;
  return 1.0 - fastDiv((1.0 - q.KD) * (1.0 + q.Kvel * Gp), 1.0 + q.KPKA);
}

cplx ModeLoop::Hdelta(double w) const {
  const LoopPoint q = at(w);
  return fastDiv(q.Gv, 1.0 - L(q, View::Velocity));  // eq. (13c): H_delta = G_P P^-1
}

Eigen::Matrix2cd ModeLoop::Lk(double w, View v, const Mat2& Gamma, int k) const {
  const cplx l = L(w, v);
  return l * Eigen::Matrix2cd::Identity() + Ek(Gamma, k).cast<cplx>() * (1.0 - l);  // eq. (19)
}

Mat2 Ek(const Mat2& Gamma, int k) {
  Mat2 E = Mat2::Zero();
  E.col(k) = Gamma.col(k);
  return E;
}

Mat2 gammaMatrix(const Vec2& direction, double gamma_max) {
  Mat2 G = Mat2::Zero();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      if (i != j) G(i, j) = gammaFromDirection(direction, i, j, gamma_max);  // eq. (18)
  return G;
}

int dominantAxis(const Vec2& direction) {
  return std::abs(direction[0]) >= std::abs(direction[1]) ? 0 : 1;
}

std::array<cplx, 2> eigenvalues2(const Eigen::Matrix2cd& M) {
  const cplx a = M(0, 0), b = M(0, 1), c = M(1, 0), d = M(1, 1);
  const cplx mean = 0.5 * (a + d), half = 0.5 * (a - d);
  const cplx root = std::sqrt(half * half + b * c);
  return {mean + root, mean - root};
}

}  // namespace fivebar::analysis
