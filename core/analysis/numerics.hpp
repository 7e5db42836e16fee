#pragma once
// Numerical building blocks of the frequency-domain analysis (core/analysis/analysis.hpp):
// state-space realizations of rational transfer functions, the matrix exponential, the exact
// zero-order-hold discretization of the continuous plant, the L1 norm of an impulse response
// (eq. 17), an adaptive frequency grid for loci, and scalar root/minimum finders.

#include <cmath>
#include <complex>
#include <functional>
#include <vector>

#include <Eigen/Dense>

#include "core/control/transfer_function.hpp"

namespace fivebar::analysis {

using fivebar::cplx;

/// a / b without the C99 Annex G special-value handling of the library's complex division
/// (__divdc3), for finite values of moderate size as in these loops (|b|^2 must not overflow).
inline cplx fastDiv(cplx a, cplx b) {
  const double d = b.real() * b.real() + b.imag() * b.imag();
  return {(a.real() * b.real() + a.imag() * b.imag()) / d,
          (a.imag() * b.real() - a.real() * b.imag()) / d};
}
/// |z| as sqrt(re^2 + im^2) (no hypot: no overflow protection needed here).
inline double fastAbs(cplx z) {
  return std::sqrt(z.real() * z.real() + z.imag() * z.imag());
}
/// Polynomial with ascending coefficients at x (Horner).
inline cplx polyAt(const std::vector<double>& c, cplx x) {
  cplx y = 0;
  for (size_t i = c.size(); i-- > 0;) y = y * x + c[i];
  return y;
}
/// g(s) = num(s)/den(s).
inline cplx tfAt(const Tf& g, cplx s) {
  return fastDiv(polyAt(g.num.c, s), polyAt(g.den.c, s));
}
/// g(z) of a DiscreteTf from z^-1 (for z = e^{jwTs}, z^-1 = conj(z)).
inline cplx dtfAt(const DiscreteTf& g, cplx zi) {
  return fastDiv(polyAt(g.b, zi), polyAt(g.a, zi));
}

/// Controllable canonical realization of a proper Tf: g(s) = C (sI - A)^-1 B + D.
struct StateSpace {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  double D = 0;
  int order() const { return static_cast<int>(A.rows()); }
};
/// Throws std::invalid_argument for an improper g or a zero denominator.
StateSpace toStateSpace(const Tf& g);

/// e^M for a small dense matrix: scaling and squaring with a Taylor series (exact to rounding
/// for the orders used here, n <= 4).
Eigen::MatrixXd expm(const Eigen::MatrixXd& M);

/// Poles of g (roots of the denominator, from the companion matrix).
std::vector<cplx> poles(const Tf& g);

/// Zero-order-hold discretization at Ts: the continuous g driven by a command held over each
/// sample and sampled at the sample instants, G(z) = (1 - z^-1) Z{g(s)/s}. Built from
/// Phi = e^{A Ts}, Gamma = int_0^Ts e^{A t} dt B and the characteristic polynomial and
/// adjugate of Phi (Faddeev-LeVerrier). Poles of g at s = 0 map to z = 1.
DiscreteTf zoh(const Tf& g, double Ts);

/// ||g||_1 = int_0^inf |h(t)| dt (+ |D| for the impulse of a biproper g): the peak-to-peak
/// gain of eq. (17). h(t) = C e^{At} B is stepped exactly (Phi = e^{A dt}) with dt a small
/// fraction of the fastest time constant or period, integrated by Simpson's rule; intervals
/// where h changes sign (the kinks of |h|) are sub-stepped 64 times with trapezoids split at the
/// interpolated zero. Up to 40 times the slowest time constant. Returns +inf for an unstable g.
double l1Norm(const Tf& g);

/// Root of a continuous g on [a, b] with g(a) g(b) <= 0, by bisection (in log w when
/// `logScale` and a > 0), to relative width 1e-14.
double bisectRoot(const std::function<double(double)>& g, double a, double b, bool logScale = true);

/// Minimum of a unimodal g on [a, b] by golden-section search (in log w when a > 0).
double goldenMin(const std::function<double(double)>& g, double a, double b, int iterations = 32);

/// Settings of the adaptive frequency grid of a locus.
struct GridSettings {
  int per_decade = 6;          ///< initial log-spaced nodes per decade
  double max_bend_deg = 3.0;   ///< refine where successive chords turn by more than this
  double max_rel_step = 0.25;  ///< ... or a chord exceeds this fraction of |value|
  double floor = 1e-2;         ///< |value| below this counts as this for the relative step
  int max_depth = 10;          ///< bisections of one initial interval, at most
};

/// Samples f on [w0, w1] (0 < w0 < w1), dense where the locus bends or moves fast: each initial
/// interval [a, b] is split at its geometric mean m while the chords f(a)->f(m)->f(b) turn by
/// more than max_bend_deg or |f(b) - f(a)| exceeds max_rel_step max(min(|f(a)|, |f(b)|), floor).
/// Appends to w and v in increasing w; w0 and w1 are nodes.
void adaptiveGrid(const std::function<cplx(double)>& f, double w0, double w1, const GridSettings& s,
                  std::vector<double>& w, std::vector<cplx>& v);

}  // namespace fivebar::analysis
