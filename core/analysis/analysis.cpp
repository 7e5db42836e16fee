#include "core/analysis/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "core/common/error.hpp"
#include "core/control/anti_windup.hpp"

namespace fivebar::analysis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = std::numbers::pi;

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

/// Drops intersections / crossings closer than 1e-9 (relative) in w to a previous one.
template <class T, class W>
void dedupe(std::vector<T>& v, W w) {
  std::vector<T> out;
  for (const T& x : v) {
    bool dup = false;
    for (const T& y : out) dup = dup || std::abs(w(x) - w(y)) <= 1e-9 * std::abs(w(y));
    if (!dup) out.push_back(x);
  }
  v.swap(out);
}

/// Minimum of g over the grid w (values gv), refined by golden section around the best node.
std::pair<double, double> gridMin(const std::function<double(double)>& g,
                                  const std::vector<double>& w, const std::vector<double>& gv) {
  size_t best = 0;
  for (size_t i = 1; i < gv.size(); ++i)
    if (gv[i] < gv[best]) best = i;
  const double a = w[best > 0 ? best - 1 : 0], b = w[std::min(best + 1, w.size() - 1)];
  double wm = w[best], gm = gv[best];
  if (b > a) {
    const double wr = goldenMin(g, a, b);
    const double gr = g(wr);
    if (gr < gm) {
      wm = wr;
      gm = gr;
    }
  }
  return {wm, gm};
}

}  // namespace

// ---- eq. (15): describing function of the saturation -------------------------------------

double describingFunction(double uhat_rel) {
  if (uhat_rel <= 1.0) return 1.0;
  const double x = 1.0 / uhat_rel;
  return 2.0 / kPi * (std::asin(x) + x * std::sqrt(1.0 - x * x));
}

double describingFunctionInverse(double n) {
  if (n >= 1.0) return 1.0;
  if (!(n > 0.0)) return kInf;
  // With x = u_max/u^, N = (2/pi)(asin x + x sqrt(1 - x^2)) rises monotonically on [0, 1]
  // (dN/dx = (4/pi) sqrt(1 - x^2)): bisection in x.
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 80; ++i) {
    const double x = 0.5 * (lo + hi);
    (describingFunction(1.0 / x) < n ? lo : hi) = x;
  }
  return 2.0 / (lo + hi);
}

// ---- eq. (16): harmonic balance --------------------------------------------------------------

double distanceToRay(cplx z) {
  return z.real() <= -1.0 ? std::abs(z.imag()) : fastAbs(z + 1.0);
}

std::vector<Intersection> harmonicBalance(const std::function<cplx(double)>& f,
                                          const std::vector<double>& w, const std::vector<cplx>& v,
                                          bool closed_end) {
  std::vector<Intersection> out;
  const auto finish = [&](double ws, cplx z, cplx tangent) {
    if (!(z.real() <= -1.0)) return;
    Intersection x;
    x.w = ws;
    x.point = z;
    x.uhat_rel = describingFunctionInverse(-1.0 / z.real());          // N(u^) = -1/(-L_v)
    x.residual = std::abs(z * describingFunction(x.uhat_rel) + 1.0);  // |-L_v N + 1|
    // Loeb: -1/N moves towards -inf with u^; stable iff that is to the left of the locus,
    // cross(t, -1) = Im(t) > 0 (header comment).
    x.stable = tangent.imag() > 0;
    out.push_back(x);
  };
  const auto im = [&](double ww) { return f(ww).imag(); };
  for (size_t i = 0; i + 1 < v.size(); ++i) {
    const double i0 = v[i].imag(), i1 = v[i + 1].imag();
    if ((i0 < 0) == (i1 < 0) && i1 != 0.0) continue;
    // Where the chord meets the real axis: far right of -1 means no intersection (the grid is
    // fine enough that the locus stays within one chord length of it).
    const cplx c = v[i + 1] - v[i];
    const double t = i0 / (i0 - i1);
    const double reCross = v[i].real() + t * c.real();
    if (reCross > -1.0 + fastAbs(c)) continue;
    const double ws = bisectRoot(im, w[i], w[i + 1]);
    const double h = 1e-6 * ws;
    finish(ws, f(ws), (f(ws + h) - f(ws - h)) / (2 * h));
  }
  if (closed_end && v.size() >= 2) {
    // At the Nyquist frequency f is real and the negative-frequency branch joins: a crossing.
    const double wn = w.back(), h = 1e-6 * wn;
    const cplx z = v.back();
    finish(wn, cplx(z.real(), 0.0), (z - f(wn - h)) / h);
  }
  dedupe(out, [](const Intersection& x) { return x.w; });
  return out;
}

// ---- margins ---------------------------------------------------------------------------------

LoopMargins loopMargins(const std::function<cplx(double)>& L, const std::vector<double>& w,
                        const std::vector<cplx>& v, bool closed_end) {
  LoopMargins m;
  m.w_c = kNaN;
  m.phase_margin_deg = kNaN;
  // Gain crossover: the highest |L| = 1.
  const auto lm = [&](double ww) { return std::log(fastAbs(L(ww))); };
  for (size_t i = v.size() - 1; i-- > 0;) {
    if ((fastAbs(v[i]) >= 1.0) != (fastAbs(v[i + 1]) >= 1.0)) {
      m.w_c = bisectRoot(lm, w[i], w[i + 1]);
      break;
    }
  }
  if (std::isfinite(m.w_c)) {
    double pm = std::arg(L(m.w_c)) * 180.0 / kPi + 180.0;
    if (pm > 180.0) pm -= 360.0;
    m.phase_margin_deg = pm;
  }
  // Phase crossovers: L real and negative.
  std::vector<double> wp;
  const auto im = [&](double ww) { return L(ww).imag(); };
  for (size_t i = 0; i + 1 < v.size(); ++i) {
    const double i0 = v[i].imag(), i1 = v[i + 1].imag();
    if ((i0 < 0) == (i1 < 0) && i1 != 0.0) continue;
    if (v[i].real() > 0 && v[i + 1].real() > 0) continue;
    const double ws = bisectRoot(im, w[i], w[i + 1]);
    if (L(ws).real() < 0) wp.push_back(ws);
  }
  if (closed_end && v.back().real() < 0) wp.push_back(w.back());
  dedupe(wp, [](double x) { return x; });
  std::sort(wp.begin(), wp.end());
  m.w_180 = kNaN;
  m.gain_margin_db = kInf;
  m.w_180_low = kNaN;
  m.gain_reduction_margin_db = kInf;
  for (double x : wp) {
    const double g = std::abs(L(x));
    const bool above = std::isfinite(m.w_c) ? x > m.w_c : g < 1.0;
    if (above && !std::isfinite(m.w_180)) {
      m.w_180 = x;
      m.gain_margin_db = -20.0 * std::log10(g);
    }
    if (!above) {
      m.w_180_low = x;  // the highest below w_c wins
      m.gain_reduction_margin_db = 20.0 * std::log10(g);
    }
  }
  return m;
}

// ---- the analysis ----------------------------------------------------------------------------

namespace {

struct Range {
  double lo, hi;
  bool closed_end;
};

/// The numbers of a verdict: intersections (eq. 16), closest approach, min Re.
Verdict makeVerdict(const Locus& l, const std::function<cplx(double)>& f, bool applicable,
                    bool closed_end) {
  Verdict vd;
  vd.mode = l.mode;
  vd.view = l.view;
  vd.sampled = l.sampled;
  vd.applicable = applicable;
  std::vector<double> re(l.value.size()), dist(l.value.size());
  for (size_t i = 0; i < l.value.size(); ++i) {
    re[i] = l.value[i].real();
    dist[i] = distanceToRay(l.value[i]);
  }
  vd.min_re = gridMin([&](double w) { return f(w).real(); }, l.w, re).second;
  if (applicable) vd.intersections = harmonicBalance(f, l.w, l.value, closed_end);
  vd.limit_cycle = !vd.intersections.empty();
  if (vd.limit_cycle) {
    vd.margin = 0;
    vd.w_closest = vd.intersections.front().w;
  } else {
    const auto [wm, dm] = gridMin([&](double w) { return distanceToRay(f(w)); }, l.w, dist);
    vd.w_closest = wm;
    vd.margin = dm;
  }
  return vd;
}

/// The verdict's sentence.
void describe(Verdict& vd, double u_max, double w_end) {
  std::ostringstream s;
  s << name(vd.mode) << ", " << vd.view << " view" << (vd.sampled ? " (sampled)" : "") << ": ";
  if (!vd.applicable) {
    s << "harmonic balance not applicable: clamping switches the integrator off while saturated, "
         "no LTI "
         "loop around the saturation (locus: the unclamped, linear loop)";
  } else if (vd.limit_cycle) {
    for (size_t i = 0; i < vd.intersections.size(); ++i) {
      const Intersection& x = vd.intersections[i];
      s << (i ? "; " : "") << "limit cycle at w = " << fmt("%.1f", x.w) << " rad/s ("
        << fmt("%.1f", x.w / (2 * kPi)) << " Hz), u^ = " << fmt("%.2f", x.uhat_rel) << " u_max ("
        << fmt("%.1f", x.uhat_rel * u_max) << " m/s^2), -L_v = " << fmt("%.3f", x.point.real())
        << ": "
        << (x.stable ? "stable (a sustained oscillation of that amplitude)"
                     : "unstable (amplitudes below u^ decay, above grow: u^ bounds the region from "
                       "which the saturated loop recovers)");
    }
  } else {
    s << "no limit cycle predicted; closest approach to -1/N: " << fmt("%.4f", vd.margin)
      << " at w = " << fmt("%.1f", vd.w_closest) << " rad/s";
    if (vd.w_closest >= w_end * (1 - 1e-6))
      s << (vd.sampled ? " (the Nyquist frequency)"
                       : " (the end of the range: approached as w -> inf)");
    if (vd.min_re > -1.0)
      s << "; Re(-L_v) >= " << fmt("%.4f", vd.min_re)
        << " > -1 for every w (the locus stays right of the line "
        << "through -1/N)";
  }
  vd.text = s.str();
}

}  // namespace

AnalysisResult analyze(const ParamSet& p, const AnalysisOptions& o) {
  validate(p);
  if (o.modes.empty()) throw ParamError("analysis modes", "at least one mode", "none");
  if (!(o.direction.norm() > 0) || !std::isfinite(o.direction.norm()))
    throw ParamError("analysis direction", "a nonzero finite vector",
                     "(" + fmt("%g", o.direction[0]) + ", " + fmt("%g", o.direction[1]) + ")");
  AnalysisResult r;
  const AxisDesign d(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  r.cascade = d.c;
  r.T1 = d.T1;
  r.T2 = d.T2;
  r.Ts = p.controller.Ts;
  r.T_el = d.T_el;
  r.plant_T_el = p.plant.T_el;
  r.direction = o.direction;
  r.k = dominantAxis(o.direction);
  r.u_max = p.saturation.u_max[r.k];
  r.Gamma = gammaMatrix(o.direction, p.anti_windup.gamma_max);
  r.sampled = o.sampled;

  // Filters (eq. 11, 14), discretized as the controller does; the plant by zero-order hold.
  const Discretization disc = p.controller.discretization;
  r.KA = d.KA();
  r.KD = d.KD();
  r.Kvel = d.Kvel();
  r.Kpos = d.Kpos();
  r.KA_d = discretize(r.KA, r.Ts, disc);
  r.KD_d = discretize(r.KD, r.Ts, disc);
  r.Kvel_d = discretize(r.Kvel, r.Ts, disc);
  r.Kpos_d = discretize(r.Kpos, r.Ts, disc);
  const PlantFilters sampledPlant(p, true);
  r.Gp_d = sampledPlant.Gv.d;
  r.Gx_d = sampledPlant.Gx.d;

  // Frequency range: well below the slowest time constant, up to 10/T_el (continuous) or the
  // Nyquist frequency pi/Ts (sampled).
  bool backcalc = false;
  for (const auto& m : o.modes) backcalc = backcalc || m == AwMode::Backcalc || m == AwMode::Vector;
  const double slow = std::max({d.c.T_L, d.c.T_I, d.T1, backcalc ? p.anti_windup.T_t : 0.0});
  r.w_min = 0.01 / slow;
  r.w_max = 10.0 / std::min({d.T_el, r.plant_T_el, d.T2});
  r.w_nyquist = kPi / r.Ts;
  const Range cont{r.w_min, std::max(r.w_max, 10 * r.w_min), false};
  const Range samp{r.w_min, r.w_nyquist, true};

  // Loci and verdicts.
  std::vector<bool> passes{false};
  if (o.sampled) passes.push_back(true);
  std::map<std::string, size_t> cache;  // loop -> index of its first locus in r.loci
  const auto loopKey = [](AwMode m) -> std::string {
    if (m == AwMode::Saturated || m == AwMode::Clamping) return "linear";
    if (m == AwMode::Vector) return "backcalc";
    return name(m);
  };
  for (bool sampled : passes) {
    const Range& rg = sampled ? samp : cont;
    const PlantFilters plant(p, sampled);
    for (const AwMode mode : o.modes) {
      const ModeLoop loop(p, mode, sampled, o.realization, plant);
      for (View view : {View::Velocity, View::Full}) {
        Locus l;
        l.mode = mode;
        l.view = viewName(view);
        l.sampled = sampled;
        std::function<cplx(double)> f;
        if (mode == AwMode::Awca) {
          // eq. (19), (20): eigenvalues of -L_v,k
          f = [&, view](double w) { return eigenvalues2(-loop.Lk(w, view, r.Gamma, r.k))[0]; };
          l.note = "lambda_1{-L_v,k} of eq. (19) for k = " + std::to_string(r.k) +
                   " and Gamma of the direction; eq. (20): both eigenvalues equal -L_v";
        } else {
          f = [&, view](double w) { return loop.minusL(w, view); };
          if (mode == AwMode::Clamping)
            l.note = "the linear loop (clamping is linear only while it does not clamp)";
          else if (mode == AwMode::Vector)
            l.note =
                "back-calculation's loop (K_P K_A = 1/(T_t s)) around the direction-preserving "
                "saturation";
          else if (mode == AwMode::Backcalc)
            l.note = "K_P K_A = 1/(T_t s): L = 1 - (1 + K_P G')T_t s/(T_t s + 1)";
          else if (mode == AwMode::Linear || mode == AwMode::Saturated)
            l.note = "K_A = K_D = 0: L = -K_P G'";
          else
            l.note = "eq. (14) realized by K_A with K_D = 0";
        }
        // Modes that share a loop (linear, saturated, clamping; backcalc, vector) share the grid.
        const std::string key = std::string(sampled ? "d/" : "c/") + l.view + "/" + loopKey(mode);
        long cached = -1;
        if (const auto it = cache.find(key); it != cache.end()) {
          cached = static_cast<long>(it->second);
          l.w = r.loci[it->second].w;
          l.value = r.loci[it->second].value;
        } else {
          adaptiveGrid(f, rg.lo, rg.hi, o.grid, l.w, l.value);
          cache[key] = r.loci.size();
        }
        if (mode == AwMode::Awca) {
          for (size_t i = 0; i < l.w.size(); ++i) {
            const auto ev = eigenvalues2(-loop.Lk(l.w[i], view, r.Gamma, r.k));
            const cplx ref = loop.minusL(l.w[i], view);
            l.eigen_spread = std::max(l.eigen_spread, fastAbs(ev[0] - ev[1]) / fastAbs(ev[0]));
            l.eigen_deviation = std::max(l.eigen_deviation, fastAbs(ev[0] - ref) / fastAbs(ref));
          }
        }
        Verdict vd;
        if (cached >= 0 && r.verdicts[cached].applicable == loop.lti()) {
          vd = r.verdicts[cached];  // the same loop: the same numbers
          vd.mode = mode;
        } else {
          vd = makeVerdict(l, f, loop.lti(), rg.closed_end);
        }
        describe(vd, r.u_max, rg.hi);
        r.verdicts.push_back(std::move(vd));
        r.loci.push_back(std::move(l));
      }
    }
  }

  // -1/N(u^), eq. (15)
  constexpr int kDf = 121;
  for (int i = 0; i < kDf; ++i) {
    const double a = std::pow(100.0, static_cast<double>(i) / (kDf - 1));
    r.df.uhat_rel.push_back(a);
    r.df.value.emplace_back(-1.0 / describingFunction(a), 0.0);
  }

  // Norms of the design (eq. 14, 17, 21).
  const Tf Hd = d.Hdelta();
  r.norms.Hdelta_L1 = l1Norm(Hd);
  {
    std::vector<double> w;
    std::vector<cplx> v;
    adaptiveGrid([&](double ww) { return tfAt(Hd, cplx(0.0, ww)); }, cont.lo, cont.hi, o.grid, w,
                 v);
    std::vector<double> neg(v.size());
    for (size_t i = 0; i < v.size(); ++i) neg[i] = -fastAbs(v[i]);
    auto [wm, gm] = gridMin([&](double ww) { return -fastAbs(tfAt(Hd, cplx(0.0, ww))); }, w, neg);
    r.norms.Hdelta_Hinf = -gm;
    r.norms.Hdelta_Hinf_w = wm;
    const double dc = std::abs(Hd(cplx(0.0, 0.0)));
    if (dc >= r.norms.Hdelta_Hinf) {
      r.norms.Hdelta_Hinf = dc;
      r.norms.Hdelta_Hinf_w = 0;
    }
  }
  const Tf Lv = d.Lv();
  r.norms.Lv_Hinf = Lv.den(0.0) == 0.0 ? kInf : 0.0;  // eq. (14): pole at s = 0
  if (std::isfinite(r.norms.Lv_Hinf)) {
    std::vector<double> w;
    std::vector<cplx> v;
    adaptiveGrid([&](double ww) { return tfAt(Lv, cplx(0.0, ww)); }, cont.lo, cont.hi, o.grid, w,
                 v);
    for (const cplx& x : v) r.norms.Lv_Hinf = std::max(r.norms.Lv_Hinf, fastAbs(x));
  }
  r.norms.Lv_feedthrough = std::abs(d.LvInf());
  for (int k = 0; k < 2; ++k) {
    double s2 = 1.0;
    for (int i = 0; i < 2; ++i)
      if (i != k) s2 += r.Gamma(i, k) * r.Gamma(i, k);
    r.norms.eq21_per_axis.push_back(std::sqrt(s2) * d.T1);  // eq. (21)
  }
  r.norms.Hdelta_Hinf_sampled = o.sampled ? 0.0 : kNaN;  // computed with the sampled margins below
  r.norms.eq21_factor =
      *std::max_element(r.norms.eq21_per_axis.begin(), r.norms.eq21_per_axis.end());

  // Margins of the nominal loops (the linear controller's filters).
  for (bool sampled : passes) {
    const Range& rg = sampled ? samp : cont;
    const ModeLoop lin(p, AwMode::Linear, sampled, "KA",
                       sampled ? sampledPlant : PlantFilters(p, false));
    const auto margins = [&](const std::function<cplx(const LoopPoint&)>& g) {
      const auto L = [&](double w) { return g(lin.at(w)); };
      std::vector<double> w;
      std::vector<cplx> v;
      adaptiveGrid(L, rg.lo, rg.hi, o.grid, w, v);
      return loopMargins(L, w, v, rg.closed_end);
    };
    // velocity loop: K_vel G_P; position loop: K_pos T_vel / s with the closed velocity loop
    // inside, T_vel = K_vel G_P/(1 + K_vel G_P) (sampled: K_pos K_vel G_x/(1 + K_vel G_v));
    // the cascade broken at u: K_vel (G_P + K_pos G_P/s).
    const LoopMargins mv = margins([](const LoopPoint& q) { return q.Kvel * q.Gv; });
    const LoopMargins mp =
        margins([](const LoopPoint& q) { return q.Kpos * q.Kvel * q.Gx / (1.0 + q.Kvel * q.Gv); });
    const LoopMargins mu =
        margins([](const LoopPoint& q) { return q.Kvel * (q.Gv + q.Kpos * q.Gx); });
    (sampled ? r.velocity_sampled : r.velocity) = mv;
    (sampled ? r.position_sampled : r.position) = mp;
    (sampled ? r.cascade_u_sampled : r.cascade_u) = mu;
    if (sampled) {
      const ModeLoop aw(p, AwMode::Awcs, true, o.realization, sampledPlant);
      std::vector<double> w;
      std::vector<cplx> v;
      adaptiveGrid([&](double ww) { return aw.Hdelta(ww); }, rg.lo, rg.hi, o.grid, w, v);
      for (const cplx& x : v)
        r.norms.Hdelta_Hinf_sampled = std::max(r.norms.Hdelta_Hinf_sampled, fastAbs(x));
    }
  }
  return r;
}

// ---- output ----------------------------------------------------------------------------------

namespace {

nlohmann::json num(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

nlohmann::json tfJson(const Tf& g) {
  return {{"num", g.num.c}, {"den", g.den.c}, {"text", g.str()}};
}
nlohmann::json dtfJson(const DiscreteTf& g) {
  return {{"b", g.b}, {"a", g.a}, {"Ts", g.Ts}};
}

nlohmann::json marginsJson(const LoopMargins& m) {
  return {{"w_c", num(m.w_c)},
          {"phase_margin_deg", num(m.phase_margin_deg)},
          {"w_180", num(m.w_180)},
          {"gain_margin_db", num(m.gain_margin_db)},
          {"w_180_low", num(m.w_180_low)},
          {"gain_reduction_margin_db", num(m.gain_reduction_margin_db)}};
}

std::string marginsLine(const char* name, const LoopMargins& m) {
  std::ostringstream s;
  s << "  " << std::left << std::setw(42) << name << std::right << "w_c = " << fmt("%8.2f", m.w_c)
    << " rad/s, PM = " << fmt("%6.2f", m.phase_margin_deg) << " deg, ";
  if (std::isfinite(m.w_180))
    s << "GM = " << fmt("%.2f", m.gain_margin_db) << " dB at " << fmt("%.1f", m.w_180) << " rad/s";
  else
    s << "GM = inf (no phase crossover above w_c)";
  if (std::isfinite(m.w_180_low))
    s << ", gain reduction margin " << fmt("%.2f", m.gain_reduction_margin_db) << " dB at "
      << fmt("%.1f", m.w_180_low) << " rad/s";
  s << "\n";
  return s.str();
}

std::string coeffs(const std::vector<double>& c) {
  std::ostringstream s;
  s << "[";
  for (size_t i = 0; i < c.size(); ++i) s << (i ? ", " : "") << fmt("%.10g", c[i]);
  s << "]";
  return s.str();
}

}  // namespace

nlohmann::json toJson(const AnalysisResult& r) {
  nlohmann::json j;
  j["format"] = "fivebar-analysis";
  j["version"] = 1;
  j["cascade"] = {{"V1", r.cascade.V1},
                  {"T_I", r.cascade.T_I},
                  {"V2", r.cascade.V2},
                  {"T_R", r.cascade.T_R},
                  {"T_L", r.cascade.T_L}};
  j["T1"] = r.T1;
  j["T2"] = r.T2;
  j["Ts"] = r.Ts;
  j["T_el"] = r.T_el;
  j["plant_T_el"] = r.plant_T_el;
  j["u_max"] = r.u_max;
  j["direction"] = {r.direction[0], r.direction[1]};
  j["k"] = r.k;
  j["Gamma"] = {{r.Gamma(0, 0), r.Gamma(0, 1)}, {r.Gamma(1, 0), r.Gamma(1, 1)}};
  j["w_min"] = r.w_min;
  j["w_max"] = r.w_max;
  j["w_nyquist"] = r.w_nyquist;
  j["sampled"] = r.sampled;
  j["filters"] = {{"KA", tfJson(r.KA)},          {"KD", tfJson(r.KD)},
                  {"Kvel", tfJson(r.Kvel)},      {"Kpos", tfJson(r.Kpos)},
                  {"KA_d", dtfJson(r.KA_d)},     {"KD_d", dtfJson(r.KD_d)},
                  {"Kvel_d", dtfJson(r.Kvel_d)}, {"Kpos_d", dtfJson(r.Kpos_d)},
                  {"Gp_d", dtfJson(r.Gp_d)},     {"Gx_d", dtfJson(r.Gx_d)}};
  j["norms"] = {{"Hdelta_L1", num(r.norms.Hdelta_L1)},
                {"Hdelta_Hinf", num(r.norms.Hdelta_Hinf)},
                {"Hdelta_Hinf_w", num(r.norms.Hdelta_Hinf_w)},
                {"Lv_Hinf", num(r.norms.Lv_Hinf)},
                {"Lv_feedthrough", num(r.norms.Lv_feedthrough)},
                {"eq21_factor", num(r.norms.eq21_factor)},
                {"eq21_per_axis", r.norms.eq21_per_axis},
                {"Hdelta_Hinf_sampled", num(r.norms.Hdelta_Hinf_sampled)}};
  j["margins"] = {{"velocity", marginsJson(r.velocity)},
                  {"position", marginsJson(r.position)},
                  {"cascade_u", marginsJson(r.cascade_u)}};
  if (r.sampled) {
    j["margins"]["velocity_sampled"] = marginsJson(r.velocity_sampled);
    j["margins"]["position_sampled"] = marginsJson(r.position_sampled);
    j["margins"]["cascade_u_sampled"] = marginsJson(r.cascade_u_sampled);
  }
  nlohmann::json vs = nlohmann::json::array();
  for (const Verdict& v : r.verdicts) {
    nlohmann::json xs = nlohmann::json::array();
    for (const Intersection& x : v.intersections)
      xs.push_back({{"w", x.w},
                    {"uhat_rel", x.uhat_rel},
                    {"re", x.point.real()},
                    {"im", x.point.imag()},
                    {"stable", x.stable},
                    {"residual", x.residual}});
    vs.push_back({{"mode", name(v.mode)},
                  {"view", v.view},
                  {"sampled", v.sampled},
                  {"applicable", v.applicable},
                  {"limit_cycle", v.limit_cycle},
                  {"intersections", xs},
                  {"margin", num(v.margin)},
                  {"w_closest", num(v.w_closest)},
                  {"min_re", num(v.min_re)},
                  {"text", v.text}});
  }
  j["verdicts"] = vs;
  nlohmann::json ls = nlohmann::json::array();
  for (const Locus& l : r.loci) {
    std::vector<double> re, im;
    for (const cplx& z : l.value) {
      re.push_back(z.real());
      im.push_back(z.imag());
    }
    ls.push_back({{"mode", name(l.mode)},
                  {"view", l.view},
                  {"sampled", l.sampled},
                  {"w", l.w},
                  {"re", re},
                  {"im", im},
                  {"eigen_spread", l.eigen_spread},
                  {"eigen_deviation", l.eigen_deviation},
                  {"note", l.note}});
  }
  j["loci"] = ls;
  std::vector<double> dre;
  for (const cplx& z : r.df.value) dre.push_back(z.real());
  j["df"] = {{"uhat_rel", r.df.uhat_rel}, {"re", dre}};
  return j;
}

std::string lociCsv(const AnalysisResult& r) {
  std::string s = "mode,view,sampled,w,re,im\n";
  char buf[160];
  for (const Locus& l : r.loci)
    for (size_t i = 0; i < l.w.size(); ++i) {
      std::snprintf(buf, sizeof buf, ",%d,%.17g,%.17g,%.17g\n", l.sampled ? 1 : 0, l.w[i],
                    l.value[i].real(), l.value[i].imag());
      s += name(l.mode) + "," + l.view + buf;
    }
  return s;
}

std::string report(const AnalysisResult& r) {
  std::ostringstream s;
  const CascadeDesign& c = r.cascade;
  s << "FIVEBAR anti-windup analysis (eq. 11-22)\n\n";
  s << "Cascade, eq. (12): V1 = " << fmt("%.4g", c.V1) << " 1/s, T_I = " << fmt("%.4g", c.T_I * 1e3)
    << " ms, V2 = " << fmt("%.4g", c.V2) << " 1/s, T_R = " << fmt("%.4g", c.T_R * 1e3)
    << " ms, T_L = " << fmt("%.4g", c.T_L * 1e3) << " ms\n";
  s << "Design, eq. (14): T1 = " << fmt("%.4g", r.T1 * 1e3)
    << " ms, T2 = " << fmt("%.4g", r.T2 * 1e3) << " ms; T_el = " << fmt("%.4g", r.T_el * 1e3)
    << " ms (plant " << fmt("%.4g", r.plant_T_el * 1e3) << " ms), Ts = " << fmt("%.4g", r.Ts * 1e3)
    << " ms, u_max = " << fmt("%.4g", r.u_max) << " m/s^2\n\n";
  s << "Filters (continuous):\n";
  s << "  K_vel = " << r.Kvel.str() << "\n  K_pos = " << r.Kpos.str()
    << "\n  K_A   = " << r.KA.str() << "   (K_D = 0)\n  K_D   = " << r.KD.str() << "   (K_A = 0)\n";
  s << "Filters (discrete, in z^-1, Ts = " << fmt("%.4g", r.Ts * 1e3) << " ms):\n";
  const auto dl = [&](const char* n, const DiscreteTf& g) {
    s << "  " << n << " b = " << coeffs(g.b) << "\n  "
      << std::string(std::char_traits<char>::length(n), ' ') << " a = " << coeffs(g.a) << "\n";
  };
  dl("K_vel", r.Kvel_d);
  dl("K_pos", r.Kpos_d);
  dl("K_A  ", r.KA_d);
  dl("K_D  ", r.KD_d);
  dl("G_P  ", r.Gp_d);
  s << "\nNorms:\n";
  s << "  ||H_delta||_1   = " << fmt("%.6g", r.norms.Hdelta_L1 * 1e3)
    << " ms (eq. 17: T1 = " << fmt("%.6g", r.T1 * 1e3) << " ms)\n";
  s << "  ||H_delta||_inf = " << fmt("%.6g", r.norms.Hdelta_Hinf * 1e3)
    << " ms at w = " << fmt("%.3g", r.norms.Hdelta_Hinf_w) << " rad/s";
  if (r.sampled) s << " (sampled " << fmt("%.6g", r.norms.Hdelta_Hinf_sampled * 1e3) << " ms)";
  s << "\n  ||L_v||_inf     = "
    << (std::isfinite(r.norms.Lv_Hinf) ? fmt("%.6g", r.norms.Lv_Hinf) : std::string("inf"))
    << " (integrator 1/(T1 s)); |L_v(j inf)| = " << fmt("%.4g", r.norms.Lv_feedthrough)
    << " = 1 - T2/T1\n";
  s << "  eq. (21): direction (" << fmt("%g", r.direction[0]) << ", " << fmt("%g", r.direction[1])
    << "), gamma(1,0) = " << fmt("%.4g", r.Gamma(1, 0))
    << ", gamma(0,1) = " << fmt("%.4g", r.Gamma(0, 1))
    << ": ||xdot_delta||_inf <= " << fmt("%.6g", r.norms.eq21_factor * 1e3)
    << " ms * ||delta||_inf (k = 0: " << fmt("%.6g", r.norms.eq21_per_axis[0] * 1e3)
    << " ms, k = 1: " << fmt("%.6g", r.norms.eq21_per_axis[1] * 1e3) << " ms)\n";
  s << "\nMargins (continuous):\n";
  s << marginsLine("velocity loop   K_vel G_P:", r.velocity);
  s << marginsLine("position loop   K_pos T_vel/s:", r.position);
  s << marginsLine("cascade at u    K_vel G_P (1 + K_pos/s):", r.cascade_u);
  if (r.sampled) {
    s << "Margins (sampled, Ts = " << fmt("%.4g", r.Ts * 1e3) << " ms):\n";
    s << marginsLine("velocity loop   K_vel G_P:", r.velocity_sampled);
    s << marginsLine("position loop   K_pos T_vel/s:", r.position_sampled);
    s << marginsLine("cascade at u    K_vel G_P (1 + K_pos/s):", r.cascade_u_sampled);
  }
  s << "\nHarmonic balance, eq. (16): -L_v(jw) N(u^) + 1 = 0 (w from " << fmt("%.3g", r.w_min)
    << " to " << fmt("%.4g", r.w_max) << " rad/s";
  if (r.sampled) s << ", sampled to pi/Ts = " << fmt("%.5g", r.w_nyquist);
  s << ")\n";
  for (const Verdict& v : r.verdicts) {
    s << "  " << v.text << "\n";
    for (const Intersection& x : v.intersections)
      s << "      intersection: w = " << fmt("%.3f", x.w)
        << " rad/s, u^/u_max = " << fmt("%.4f", x.uhat_rel)
        << ", -L_v = " << fmt("%.4f", x.point.real()) << fmt("%+.1e", x.point.imag()) << "j, "
        << (x.stable ? "stable" : "unstable") << ", |eq. 16| = " << fmt("%.1e", x.residual) << "\n";
  }
  for (const Locus& l : r.loci)
    if (l.mode == AwMode::Awca)
      s << "  awca (" << l.view << (l.sampled ? ", sampled" : "")
        << "): eq. (20) eigenvalues of -L_v,k: spread " << fmt("%.1e", l.eigen_spread)
        << ", deviation from -L_v " << fmt("%.1e", l.eigen_deviation) << "\n";
  return s.str();
}

}  // namespace fivebar::analysis
