#pragma once
// Frequency-domain analysis of the anti-windup design (paper section IV, eq. 13-22), Qt-free:
//
//  - loci of -L_v(jw) per mode in two views (core/analysis/loop.hpp): "velocity", the loop around
//    the saturation with the velocity loop only (the paper's Fig. 6), and "full", with the
//    position loop K_pos closed as well; continuous (s = jw) and, optionally, sampled
//    (z = e^{jwTs}: the controller's discrete filters, the plant by zero-order hold);
//    awca as the eigenvalues of the MIMO L_v,k of eq. (19), which equal L_v (eq. 20);
//  - the describing function N(u^) of the saturation (eq. 15) and the locus -1/N(u^);
//  - harmonic balance (eq. 16): every intersection of -L_v(jw) with -1/N(u^), the predicted
//    limit cycle (w, u^/u_max), stable or unstable by the Loeb criterion, and otherwise the
//    closest approach of the locus to -1/N (the ray (-inf, -1]) as a margin;
//  - ||H_delta||_1 (eq. 17), H-infinity norms, the velocity-difference bound of eq. (21);
//  - crossover frequencies, phase and gain margins of the nominal velocity and position loops.
//
// Harmonic balance (eq. 16): -L_v(jw) N(u^) + 1 = 0, i.e. -L_v(jw) = -1/N(u^). Since N is real
// in (0, 1], an intersection is a frequency where -L_v(jw) is real and <= -1 (Im = 0), and then
// N(u^) = -1 / (-L_v(jw)) = 1 / L_v(jw) fixes u^ (N is monotone on u^ > u_max).
//
// Loeb criterion, the convention used: the closed loop linearized with the gain N is
// 1 + N (-L_v) = 0 (u = L_v N u). At an intersection a pole pair sits at s = +-jw. Perturb the
// amplitude: -1/N(u^) moves along the real axis towards -inf as u^ grows. Crossing the positive-
// frequency locus from its right-hand side (seen walking with increasing w) to its left-hand side
// raises the counter-clockwise winding of the Nyquist contour around -1/N by one, and the mirror
// branch (negative w, through the same real point) by another: the number of closed-loop poles
// in the right half plane drops by two (Z = P - W). So the limit cycle is stable (a larger
// amplitude is damped, a smaller one grows back) exactly when increasing u^ moves -1/N to the
// left of the locus: with the tangent t = d(-L_v)/dw and the direction d = d(-1/N)/du^ = -|d|,
// cross(t, d) = Im(conj(t) d) > 0, i.e. Im(t) > 0: the locus crosses the negative real axis
// upwards. Otherwise it is unstable: amplitudes below u^ decay, above it grow; u^ then bounds
// the region from which the saturated loop recovers.

#include <complex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/analysis/loop.hpp"
#include "core/analysis/numerics.hpp"
#include "core/control/design.hpp"
#include "core/control/transfer_function.hpp"
#include "core/params/param_set.hpp"

namespace fivebar::analysis {

struct Locus {
  AwMode mode = AwMode::Awca;
  std::string view;
  bool sampled = false;
  std::vector<double> w;    ///< rad/s, increasing
  std::vector<cplx> value;  ///< -L_v(jw) (awca: the eigenvalue lambda_1{-L_v,k}, eq. 20)
  /// awca: max over w of |lambda_1 - lambda_2| / |lambda_1| of -L_v,k (eq. 20: 0); else 0.
  double eigen_spread = 0;
  /// awca: max over w of |lambda_1{-L_v,k} + L_v| / |L_v| (eq. 20: 0); else 0.
  double eigen_deviation = 0;
  std::string note;  ///< how the locus is obtained (e.g. clamping: the linear loop)
};

struct DfLocus {
  std::vector<double> uhat_rel;  ///< u^/u_max, from 1 to 100
  std::vector<cplx> value;       ///< -1/N(u^): from -1 to -inf along the negative real axis
};

struct Intersection {
  double w = 0;         ///< rad/s
  double uhat_rel = 0;  ///< u^/u_max of the limit cycle (amplitude of u at the saturation)
  cplx point;           ///< -L_v(jw) at the intersection
  bool stable = false;  ///< Loeb criterion (see the header comment)
  double residual = 0;  ///< |-L_v(jw) N(u^) + 1| (eq. 16)
};

struct Verdict {
  AwMode mode = AwMode::Awca;
  std::string view;
  bool sampled = false;
  bool applicable = true;  ///< false: no LTI loop around the saturation (clamping)
  bool limit_cycle = false;
  std::vector<Intersection> intersections;
  /// Closest approach of -L_v(jw) to -1/N, i.e. min over w of the distance to the ray
  /// (-inf, -1] (0 when they intersect), and where.
  double margin = 0;
  double w_closest = 0;
  /// min over w of Re(-L_v(jw)): > -1 means the locus stays right of the line Re = -1, on which
  /// the whole -1/N locus lies (the design note's argument for eq. 14: (T2 - T1)/T1).
  double min_re = 0;
  std::string text;
};

struct LoopMargins {
  double w_c = 0;               ///< gain crossover |L| = 1 (the highest), rad/s
  double phase_margin_deg = 0;  ///< 180 deg + arg L(jw_c)
  double w_180 = 0;             ///< first phase crossover above w_c (NaN: none)
  double gain_margin_db = 0;    ///< -20 log10 |L(jw_180)| (+inf: no phase crossover above w_c)
  /// Conditionally stable loops: the highest phase crossover below w_c, and the gain reduction
  /// that destabilizes there, 20 log10 |L(jw_180_low)| (NaN / +inf: none).
  double w_180_low = 0;
  double gain_reduction_margin_db = 0;
};

struct Norms {
  double Hdelta_L1 = 0;    ///< ||H_delta||_1 from the impulse response (eq. 17: = T1)
  double Hdelta_Hinf = 0;  ///< sup_w |H_delta(jw)| (= T1 at w = 0 for eq. 14)
  double Hdelta_Hinf_w = 0;
  /// sup_w |L_v(jw)| of the design: +inf, L_v of eq. (14) has the integrator 1/(T1 s).
  double Lv_Hinf = 0;
  double Lv_feedthrough = 0;  ///< |L_v(j inf)| = 1 - T2/T1 < 1: the algebraic loop is solvable
  /// eq. (21), n-axis form: max_k sqrt(1 + sum_i gamma(i,k)^2) T1, in s (times ||delta||_inf
  /// bounds ||xdot_delta||_inf); per_axis[k] for each saturated axis k.
  double eq21_factor = 0;
  std::vector<double> eq21_per_axis;
  double Hdelta_Hinf_sampled = 0;  ///< of the sampled loop (NaN when it is not analyzed)
};

struct AnalysisResult {
  CascadeDesign cascade;                     ///< eq. (12)
  double T1 = 0, T2 = 0, Ts = 0, u_max = 0;  ///< u_max: of the saturated axis k (m/s^2)
  double T_el = 0, plant_T_el = 0;
  Vec2 direction{0.3, 0.15};
  int k = 0;                  ///< the saturated (dominant) axis for awca and eq. (21)
  Mat2 Gamma = Mat2::Zero();  ///< eq. (18)
  double w_min = 0, w_max = 0, w_nyquist = 0;  ///< the frequency range of the loci, rad/s
  std::vector<Locus> loci;
  DfLocus df;
  std::vector<Verdict> verdicts;
  Norms norms;
  LoopMargins velocity, position, velocity_sampled, position_sampled;
  /// The whole cascade broken at u: K_vel (G_P + K_pos G_P/s) = -L_full of the linear
  /// controller. Its gain reduction margin is where the saturation makes it oscillate.
  LoopMargins cascade_u, cascade_u_sampled;
  bool sampled = false;
  // filter coefficients
  Tf KA, KD, Kvel, Kpos;                  ///< continuous (eq. 11, 14)
  DiscreteTf KA_d, KD_d, Kvel_d, Kpos_d;  ///< as the controller discretizes them
  DiscreteTf Gp_d, Gx_d;                  ///< zero-order hold of G_P and G_P/s
};

struct AnalysisOptions {
  std::vector<AwMode> modes{AwMode::Linear, AwMode::Awcs, AwMode::Awca};
  bool sampled = false;            ///< also the sampled loci, verdicts and margins
  Vec2 direction{0.3, 0.15};       ///< direction of motion for Gamma (the paper's part 2)
  std::string realization = "KA";  ///< "KA" (K_D = 0, as the controller) or "KD" (K_A = 0)
  GridSettings grid;
};

/// Throws ParamError for invalid parameters or options.
AnalysisResult analyze(const ParamSet& p, const AnalysisOptions& o = {});

/// eq. (15), as a function of u^/u_max: 1 for u^ <= u_max, else
/// (2/pi) [asin(1/a) + (1/a) sqrt(1 - 1/a^2)].
double describingFunction(double uhat_rel);
/// The inverse of eq. (15) on (0, 1]: the u^/u_max >= 1 with N = n (1 for n >= 1).
double describingFunctionInverse(double n);

/// Harmonic balance (eq. 16) on a sampled locus f = -L_v: each sign change of Im f between
/// neighbouring nodes is refined by bisection; where Re f <= -1 there, u^ follows from
/// N(u^) = -1/f and the stability from the Loeb criterion. `closed_end`: the last node is the
/// Nyquist frequency of a sampled loop, where f is real and the mirror branch joins.
std::vector<Intersection> harmonicBalance(const std::function<cplx(double)>& f,
                                          const std::vector<double>& w, const std::vector<cplx>& v,
                                          bool closed_end = false);
/// Distance of a point of -L_v to the -1/N locus, the ray (-inf, -1].
double distanceToRay(cplx z);

/// Margins of an open loop L(jw) sampled on w (refined by bisection); `closed_end` as above.
LoopMargins loopMargins(const std::function<cplx(double)>& L, const std::vector<double>& w,
                        const std::vector<cplx>& v, bool closed_end = false);

nlohmann::json toJson(const AnalysisResult& r);
/// One row per locus point; columns: mode, view, sampled, w, re, im (value = -L_v).
std::string lociCsv(const AnalysisResult& r);
/// The human-readable report of `fivebar analyze`.
std::string report(const AnalysisResult& r);

}  // namespace fivebar::analysis
