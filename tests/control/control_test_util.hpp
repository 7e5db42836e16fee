#pragma once
// Helpers of the control-engine tests: parameter sets for the scenarios, trace access, rational
// functions in z^-1 run as difference equations, and angles between vectors.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/control/transfer_function.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/simulator.hpp"
#include "core/sim/trace.hpp"

namespace fivebar::testing {

/// The default parameter set on a built-in scenario with the given mode and plant.
inline ParamSet scenarioParams(ScenarioKind builtin, AwMode mode, PlantType plant) {
  ParamSet p;
  p.scenario.builtin = builtin;
  p.anti_windup.mode = mode;
  p.plant.type = plant;
  return p;
}

/// A custom scenario: start, then the segments.
inline ParamSet customParams(const Vec2& start, std::vector<SegmentSpec> segs, AwMode mode,
                             PlantType plant) {
  ParamSet p;
  p.scenario.builtin = ScenarioKind::Custom;
  p.scenario.start = start;
  p.scenario.segments = std::move(segs);
  p.anti_windup.mode = mode;
  p.plant.type = plant;
  return p;
}

inline SegmentSpec rest(double T) {
  SegmentSpec s;
  s.type = SegmentType::Rest;
  s.duration = T;
  return s;
}
inline SegmentSpec line(const Vec2& to, double peak_accel, double duration = 0) {
  SegmentSpec s;
  s.type = SegmentType::Line;
  s.to = to;
  s.peak_accel = peak_accel;
  s.duration = duration;
  return s;
}
inline SegmentSpec arc(const Vec2& center, double angle, double peak_accel, double duration = 0) {
  SegmentSpec s;
  s.type = SegmentType::Arc;
  s.center = center;
  s.angle = angle;
  s.peak_accel = peak_accel;
  s.duration = duration;
  return s;
}

/// max over rows of |a[c] - b[c]|, over the common length.
inline double maxColumnDiff(const Trace& a, const Trace& b, int c) {
  double m = 0;
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) m = std::max(m, std::abs(a.rows[i][c] - b.rows[i][c]));
  return m;
}
inline double maxAbs(const Trace& a, int c) {
  double m = 0;
  for (const auto& r : a.rows) m = std::max(m, std::abs(r[c]));
  return m;
}

/// Polynomial in w = z^-1 (ascending) run as a causal filter num(w)/den(w), den[0] != 0.
class RationalFilter {
 public:
  RationalFilter(Poly num, Poly den) : b_(std::move(num.c)), a_(std::move(den.c)) {
    const double a0 = a_.at(0);
    for (double& v : b_) v /= a0;
    for (double& v : a_) v /= a0;
  }
  /// y[n] = sum b_j x[n-j] - sum_{j>0} a_j y[n-j] over the whole input (zero initial state).
  std::vector<double> run(const std::vector<double>& x) const {
    std::vector<double> y(x.size(), 0.0);
    for (size_t n = 0; n < x.size(); ++n) {
      double acc = 0;
      for (size_t j = 0; j < b_.size() && j <= n; ++j) acc += b_[j] * x[n - j];
      for (size_t j = 1; j < a_.size() && j <= n; ++j) acc -= a_[j] * y[n - j];
      y[n] = acc;
    }
    return y;
  }

 private:
  std::vector<double> b_, a_;
};

/// Coefficients of the first-order Tustin map of (b0 + b1 s)/(a0 + a1 s), written out by hand
/// (s = k (1 - w)/(1 + w), k = 2/Ts): num(w)/den(w), both of degree 1 in w = z^-1.
struct FirstOrderTustin {
  Poly num, den;
};
inline FirstOrderTustin tustinFirstOrder(const Tf& g, double Ts) {
  const auto coef = [](const Poly& p, size_t i) { return i < p.c.size() ? p.c[i] : 0.0; };
  const double b0 = coef(g.num, 0), b1 = coef(g.num, 1), a0 = coef(g.den, 0), a1 = coef(g.den, 1);
  const double k = 2.0 / Ts;
  return {Poly{b0 + b1 * k, b0 - b1 * k}, Poly{a0 + a1 * k, a0 - a1 * k}};
}

/// Angle (rad) between a and b; NaN when either is zero.
inline double angleBetween(const Vec2& a, const Vec2& b) {
  const double na = a.norm(), nb = b.norm();
  if (!(na > 0) || !(nb > 0)) return std::numeric_limits<double>::quiet_NaN();
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0));
}

}  // namespace fivebar::testing
