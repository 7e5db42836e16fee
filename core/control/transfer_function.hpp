#pragma once
// Rational transfer functions in s (continuous) and z^-1 (discrete), small and exact:
// enough for the cascade (eq. 11), the anti-windup filters (eq. 13-14) and their analysis.

#include <complex>
#include <string>
#include <vector>

namespace fivebar {

using cplx = std::complex<double>;

/// Polynomial with ascending coefficients: c[0] + c[1] x + c[2] x^2 + ...
struct Poly {
  std::vector<double> c;
  Poly() = default;
  Poly(std::initializer_list<double> coeffs) : c(coeffs) {}
  explicit Poly(std::vector<double> coeffs) : c(std::move(coeffs)) {}
  int degree() const;
  cplx operator()(cplx x) const;
  double operator()(double x) const;
  Poly operator*(const Poly& o) const;
  Poly operator+(const Poly& o) const;
  Poly operator-(const Poly& o) const;
  Poly operator*(double k) const;
};

/// Continuous-time rational transfer function num(s)/den(s).
struct Tf {
  Poly num, den;
  cplx operator()(cplx s) const { return num(s) / den(s); }
  cplx atFrequency(double w) const { return (*this)(cplx(0, w)); }
  Tf operator*(const Tf& o) const { return {num * o.num, den * o.den}; }
  Tf operator+(const Tf& o) const { return {num * o.den + o.num * den, den * o.den}; }
  Tf operator-(const Tf& o) const { return {num * o.den - o.num * den, den * o.den}; }
  Tf inverse() const { return {den, num}; }
  static Tf constant(double k) { return {Poly{k}, Poly{1}}; }
  /// Human-readable "(b0 + b1 s + ...)/(a0 + a1 s + ...)".
  std::string str() const;
};

/// Discrete-time transfer function in z^-1: (b0 + b1 z^-1 + ...)/(1 + a1 z^-1 + ...).
struct DiscreteTf {
  std::vector<double> b, a;  ///< a[0] == 1
  double Ts = 0;
  /// Evaluate at z (e.g. z = exp(j w Ts)).
  cplx operator()(cplx z) const;
  cplx atFrequency(double w) const;
};

/// Tustin (bilinear) discretization s = (2/Ts)(1 - z^-1)/(1 + z^-1) of a proper Tf.
DiscreteTf tustin(const Tf& g, double Ts);

/// Direct form II transposed runner of a DiscreteTf, split for algebraic loops:
/// y[n] = b0 x[n] + z1, so feedthrough() and pending() give y before x[n] is known.
class DiscreteFilter {
 public:
  DiscreteFilter() = default;
  explicit DiscreteFilter(DiscreteTf tf);
  double feedthrough() const { return b0_; }
  double pending() const { return z_.empty() ? 0.0 : z_[0]; }
  /// y[n] for input x[n], without advancing.
  /// Advance one sample with input x[n]; returns y[n].
  double step(double x);
  void reset() { std::fill(z_.begin(), z_.end(), 0.0); }
  /// Set the state so that a constant input x gives a constant output y (bumpless start).
  const DiscreteTf& tf() const { return tf_; }
  const std::vector<double>& state() const { return z_; }
  void setState(const std::vector<double>& z) { z_ = z; }

 private:
  DiscreteTf tf_;
  double b0_ = 0;
  std::vector<double> z_;
};

}  // namespace fivebar
