#include "core/control/anti_windup.hpp"

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"

namespace fivebar {
namespace {

inline double sat(double u, double umax) {
  return std::clamp(u, -umax, umax);
}

// ---- linear, saturated, awcs, awca: the GLAWC family (eq. 13c with K_D = 0 per axis) --------
//
// Per axis, K_P = K_vel and the anti-windup feedback K_A (eq. 13c, 14; design.hpp):
//   utilde = a_ff + K_vel (e + K_A (v - utilde))
// awcs: u = utilde.  awca (eq. 25 with K_D = 0, so K_D,k = E_k = Gamma e_k e_k^T):
//   u = (I - E_k) utilde + E_k v,   i.e. u_k = utilde_k,  u_i = utilde_i + gamma(i,k)(v_k -
//   utilde_k).
// The filters are split into feedthrough and pending state, so each sample solves the
// algebraic loop exactly: utilde_i = r_i + l0 v_i with l0 = g/(1 + g), g = K_vel(inf) K_A(inf).
class GlawcLoop final : public VelocityLoop {
 public:
  enum class Kind { Linear, Saturated, Awcs, Awca };
  GlawcLoop(Kind kind, const AxisDesign& d, const AntiWindupParams& aw, double Ts,
            Discretization disc)
      : kind_(kind), aw_(aw) {
    for (int i = 0; i < 2; ++i) {
      kv_[i] = DiscreteFilter(discretize(d.Kvel(), Ts, disc));
      ka_[i] = DiscreteFilter(discretize(d.KA(), Ts, disc));
    }
  }
  std::string name() const override {
    switch (kind_) {
      case Kind::Linear:
        return "linear";
      case Kind::Saturated:
        return "saturated";
      case Kind::Awcs:
        return "awcs";
      case Kind::Awca:
        break;
    }
    return "awca";
  }
  void reset() override {
    for (int i = 0; i < 2; ++i) {
      kv_[i].reset();
      ka_[i].reset();
    }
    dir_ = Vec2::Zero();
  }

  VelocityLoopOutput step(const VelocityLoopInput& in) override {
    VelocityLoopOutput out;
    const bool aw = kind_ == Kind::Awcs || kind_ == Kind::Awca;
    Vec2 r, ut;
    double l0 = 0;
    for (int i = 0; i < 2; ++i) {
      const double kv0 = kv_[i].feedthrough();
      const double c =
          in.a_ff[i] + kv_[i].pending() + kv0 * (in.e[i] + (aw ? ka_[i].pending() : 0.0));
      const double g = aw ? kv0 * ka_[i].feedthrough() : 0.0;
      r[i] = c / (1 + g);
      l0 = g / (1 + g);
    }
    switch (kind_) {
      case Kind::Linear:
        out.u = out.v = r;
        break;
      case Kind::Saturated:
        out.u = r;
        for (int i = 0; i < 2; ++i) out.v[i] = sat(r[i], in.u_max[i]);
        break;
      case Kind::Awcs:
        for (int i = 0; i < 2; ++i) {
          out.u[i] = solveScalarLoop(r[i], l0, in.u_max[i]);
          out.v[i] = sat(out.u[i], in.u_max[i]);
        }
        break;
      case Kind::Awca:
        solveAwca(in, r, l0, out);
        break;
    }
    // utilde = r + l0 v (for linear and saturated l0 = 0: utilde = r = u).
    for (int i = 0; i < 2; ++i) ut[i] = r[i] + l0 * out.v[i];
    for (int i = 0; i < 2; ++i) {
      const double ka = aw ? ka_[i].step(out.v[i] - ut[i]) : 0.0;
      kv_[i].step(in.e[i] + ka);
    }
    return out;
  }

 private:
  void solveAwca(const VelocityLoopInput& in, const Vec2& r, double l0, VelocityLoopOutput& out) {
    // Direction of motion for Gamma (eq. 18): the reference velocity; while it rests, the
    // last direction ("last") or none ("zero", the paper's footnote: gamma = 0).
    const double speed = in.xd_ref.norm();
    if (speed > 1e-9)
      dir_ = in.xd_ref / speed;
    else if (aw_.gamma_rest == GammaRest::Zero)
      dir_ = Vec2::Zero();
    // Uncoupled solution: which axes saturate?
    Vec2 u0;
    for (int i = 0; i < 2; ++i) u0[i] = solveScalarLoop(r[i], l0, in.u_max[i]);
    const bool s0 = std::abs(u0[0]) > in.u_max[0], s1 = std::abs(u0[1]) > in.u_max[1];
    if (!s0 && !s1) {  // nothing saturates: transparent, u = utilde
      out.u = out.v = u0;
      out.k = -1;
      return;
    }
    int k;
    if (s0 && s1) {
      if (aw_.k_select == KSelect::Dominant)
        k = std::abs(in.xd_ref[0]) >= std::abs(in.xd_ref[1]) ? 0 : 1;
      else
        k = std::abs(u0[0]) / in.u_max[0] >= std::abs(u0[1]) / in.u_max[1] ? 0 : 1;
    } else {
      k = s0 ? 0 : 1;
    }
    const int i = 1 - k;
    const double gamma = gammaFromDirection(dir_, i, k, aw_.gamma_max);
    // Row k of E_k is zero: u_k = utilde_k, solved alone. Row i:
    //   u_i = r_i - gamma r_k + l0 v_i + gamma (1 - l0) v_k   (eq. 19, 25).
    out.u[k] = u0[k];
    out.v[k] = sat(out.u[k], in.u_max[k]);
    const double rho = r[i] - gamma * r[k] + gamma * (1 - l0) * out.v[k];
    out.u[i] = solveScalarLoop(rho, l0, in.u_max[i]);
    out.v[i] = sat(out.u[i], in.u_max[i]);
    out.k = k;
    out.gamma[i] = gamma;  // gamma(i,k) stored at index i
  }

  Kind kind_;
  AntiWindupParams aw_;
  DiscreteFilter kv_[2], ka_[2];
  Vec2 dir_ = Vec2::Zero();
};

// ---- clamping, backcalc, vector: the textbook PI with an explicit integrator ----------------
//
// Discrete PI: u = a_ff + V1 e + I + h w, then I <- I + Ts w, with the integrator input
// w = (V1/T_I) e (+ (v - u)/T_t for back-calculation); h = Ts/2 (Tustin, identical to the
// GLAWC family's discrete K_vel) or h = Ts (backward Euler).
class TextbookLoop final : public VelocityLoop {
 public:
  enum class Kind { Clamping, Backcalc, Vector };
  TextbookLoop(Kind kind, const AxisDesign& d, const AntiWindupParams& aw, double Ts,
               Discretization disc)
      : kind_(kind),
        V1_(d.c.V1),
        ki_(d.c.V1 / d.c.T_I),
        Ts_(Ts),
        Tt_(aw.T_t),
        h_(disc == Discretization::BackwardEuler ? Ts : Ts / 2) {}
  std::string name() const override {
    switch (kind_) {
      case Kind::Clamping:
        return "clamping";
      case Kind::Backcalc:
        return "backcalc";
      case Kind::Vector:
        break;
    }
    return "vector";
  }
  void reset() override { I_ = Vec2::Zero(); }

  VelocityLoopOutput step(const VelocityLoopInput& in) override {
    VelocityLoopOutput out;
    const double h = h_;
    Vec2 c;  // u without the tracking term
    for (int i = 0; i < 2; ++i) c[i] = in.a_ff[i] + V1_ * in.e[i] + I_[i] + h * ki_ * in.e[i];
    if (kind_ == Kind::Clamping) {
      for (int i = 0; i < 2; ++i) {
        out.u[i] = c[i];
        out.v[i] = sat(c[i], in.u_max[i]);
        // Integrate unless saturated with the error pushing further into saturation.
        const bool clamp = out.u[i] != out.v[i] && in.e[i] * out.u[i] > 0;
        if (!clamp) I_[i] += Ts_ * ki_ * in.e[i];
      }
      return out;
    }
    // Back-calculation: u = c + beta (v - u), beta = h/T_t  =>  u = r + l0 v.
    const double beta = h / Tt_, l0 = beta / (1 + beta);
    if (kind_ == Kind::Backcalc) {
      for (int i = 0; i < 2; ++i) {
        out.u[i] = solveScalarLoop(c[i] / (1 + beta), l0, in.u_max[i]);
        out.v[i] = sat(out.u[i], in.u_max[i]);
      }
    } else {
      // Direction-preserving: v = sigma u with sigma = min(1, min_i u_max,i/|u_i|). In the
      // scaled region u is parallel to c, and v is the point of the bound box along c.
      double sigma = 1;
      for (int i = 0; i < 2; ++i)
        if (std::abs(c[i]) > in.u_max[i]) sigma = std::min(sigma, in.u_max[i] / std::abs(c[i]));
      if (sigma >= 1) {
        out.u = out.v = c;
      } else {
        out.v = sigma * c;
        out.u = c / (1 + beta) + l0 * out.v;
      }
    }
    for (int i = 0; i < 2; ++i) {
      const double w = ki_ * in.e[i] + (out.v[i] - out.u[i]) / Tt_;
      I_[i] += Ts_ * w;
    }
    return out;
  }

 private:
  Kind kind_;
  double V1_, ki_, Ts_, Tt_, h_;
  Vec2 I_ = Vec2::Zero();
};

Poly substitute(const Poly& p, const Poly& num, const Poly& den, int N) {
  // sum_i p_i (num/den)^i, times den^N.
  Poly acc{0.0};
  for (int i = 0; i < static_cast<int>(p.c.size()); ++i) {
    if (p.c[i] == 0.0) continue;
    Poly term{p.c[i]};
    for (int j = 0; j < i; ++j) term = term * num;
    for (int j = i; j < N; ++j) term = term * den;
    acc = acc + term;
  }
  acc.c.resize(N + 1, 0.0);
  return acc;
}

}  // namespace

DiscreteTf discretize(const Tf& g, double Ts, Discretization method) {
  if (method == Discretization::Tustin) return tustin(g, Ts);
  // s = (1 - z^-1)/Ts
  const int N = std::max(g.num.degree(), g.den.degree());
  const Poly w{1.0 / Ts, -1.0 / Ts}, one{1.0};
  const Poly b = substitute(g.num, w, one, N), a = substitute(g.den, w, one, N);
  DiscreteTf d;
  d.Ts = Ts;
  for (double v : b.c) d.b.push_back(v / a.c[0]);
  for (double v : a.c) d.a.push_back(v / a.c[0]);
  return d;
}

double solveScalarLoop(double r, double l0, double umax) {
  if (r > (1 - l0) * umax) return r + l0 * umax;
  if (r < -(1 - l0) * umax) return r - l0 * umax;
  return r / (1 - l0);
}

double gammaFromDirection(const Vec2& dir, int i, int k, double gamma_max) {
  if (std::abs(dir[k]) < 1e-12) return 0.0;
  return std::clamp(dir[i] / dir[k], -gamma_max, gamma_max);
}

std::unique_ptr<VelocityLoop> makeVelocityLoop(AwMode mode, const AxisDesign& d,
                                               const AntiWindupParams& aw, double Ts,
                                               Discretization disc) {
  using G = GlawcLoop::Kind;
  using T = TextbookLoop::Kind;
  switch (mode) {
    case AwMode::Linear:
      return std::make_unique<GlawcLoop>(G::Linear, d, aw, Ts, disc);
    case AwMode::Saturated:
      return std::make_unique<GlawcLoop>(G::Saturated, d, aw, Ts, disc);
    case AwMode::Awcs:
      return std::make_unique<GlawcLoop>(G::Awcs, d, aw, Ts, disc);
    case AwMode::Awca:
      return std::make_unique<GlawcLoop>(G::Awca, d, aw, Ts, disc);
    case AwMode::Clamping:
      return std::make_unique<TextbookLoop>(T::Clamping, d, aw, Ts, disc);
    case AwMode::Backcalc:
      return std::make_unique<TextbookLoop>(T::Backcalc, d, aw, Ts, disc);
    case AwMode::Vector:
      return std::make_unique<TextbookLoop>(T::Vector, d, aw, Ts, disc);
  }
  throw Error("unknown anti-windup mode");
}

}  // namespace fivebar
