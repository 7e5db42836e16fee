#include "core/control/transfer_function.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fivebar {

int Poly::degree() const {
  for (int i = static_cast<int>(c.size()) - 1; i >= 0; --i)
    if (c[i] != 0.0) return i;
  return 0;
}

cplx Poly::operator()(cplx x) const {
  cplx y = 0;
  for (int i = static_cast<int>(c.size()) - 1; i >= 0; --i) y = y * x + c[i];
  return y;
}

double Poly::operator()(double x) const {
  double y = 0;
  for (int i = static_cast<int>(c.size()) - 1; i >= 0; --i) y = y * x + c[i];
  return y;
}

Poly Poly::operator*(const Poly& o) const {
  if (c.empty() || o.c.empty()) return Poly{};
  std::vector<double> r(c.size() + o.c.size() - 1, 0.0);
  for (size_t i = 0; i < c.size(); ++i)
    for (size_t j = 0; j < o.c.size(); ++j) r[i + j] += c[i] * o.c[j];
  return Poly(std::move(r));
}

Poly Poly::operator+(const Poly& o) const {
  std::vector<double> r(std::max(c.size(), o.c.size()), 0.0);
  for (size_t i = 0; i < c.size(); ++i) r[i] += c[i];
  for (size_t i = 0; i < o.c.size(); ++i) r[i] += o.c[i];
  return Poly(std::move(r));
}

Poly Poly::operator-(const Poly& o) const {
  return *this + o * -1.0;
}

Poly Poly::operator*(double k) const {
  Poly r = *this;
  for (double& v : r.c) v *= k;
  return r;
}

std::string Tf::str() const {
  const auto p = [](const Poly& q) {
    std::ostringstream s;
    s.precision(6);
    s << "(";
    bool first = true;
    for (size_t i = 0; i < q.c.size(); ++i) {
      if (q.c[i] == 0.0 && q.c.size() > 1) continue;
      if (!first) s << (q.c[i] < 0 ? " - " : " + ");
      s << (first ? q.c[i] : std::abs(q.c[i]));
      if (i == 1) s << " s";
      if (i > 1) s << " s^" << i;
      first = false;
    }
    if (first) s << "0";
    s << ")";
    return s.str();
  };
  return p(num) + "/" + p(den);
}

cplx DiscreteTf::operator()(cplx z) const {
  const cplx zi = 1.0 / z;
  cplx n = 0, d = 0, p = 1;
  for (size_t i = 0; i < std::max(b.size(), a.size()); ++i) {
    if (i < b.size()) n += b[i] * p;
    if (i < a.size()) d += a[i] * p;
    p *= zi;
  }
  return n / d;
}

cplx DiscreteTf::atFrequency(double w) const {
  return (*this)(std::polar(1.0, w * Ts));
}

DiscreteTf tustin(const Tf& g, double Ts) {
  // Substitute s = k (1 - w)/(1 + w), w = z^-1, k = 2/Ts, and multiply num and den by (1 + w)^N.
  const int N = std::max(g.num.degree(), g.den.degree());
  if (g.num.degree() > g.den.degree())
    throw std::invalid_argument("tustin: improper transfer function " + g.str());
  const double k = 2.0 / Ts;
  const auto map = [&](const Poly& p) {
    Poly acc{0.0};
    for (int i = 0; i < static_cast<int>(p.c.size()); ++i) {
      if (p.c[i] == 0.0) continue;
      Poly term{p.c[i] * std::pow(k, i)};
      for (int j = 0; j < i; ++j) term = term * Poly{1.0, -1.0};
      for (int j = i; j < N; ++j) term = term * Poly{1.0, 1.0};
      acc = acc + term;
    }
    acc.c.resize(N + 1, 0.0);
    return acc;
  };
  const Poly b = map(g.num), a = map(g.den);
  DiscreteTf d;
  d.Ts = Ts;
  const double a0 = a.c[0];
  for (double v : b.c) d.b.push_back(v / a0);
  for (double v : a.c) d.a.push_back(v / a0);
  return d;
}

DiscreteFilter::DiscreteFilter(DiscreteTf tf) : tf_(std::move(tf)) {
  const size_t n = std::max(tf_.a.size(), tf_.b.size());
  tf_.a.resize(n, 0.0);
  tf_.b.resize(n, 0.0);
  b0_ = tf_.b[0];
  z_.assign(n > 0 ? n - 1 : 0, 0.0);
}

double DiscreteFilter::step(double x) {
  const double y = b0_ * x + pending();
  const size_t n = z_.size();
  for (size_t i = 0; i < n; ++i) {
    const double next = (i + 1 < n) ? z_[i + 1] : 0.0;
    z_[i] = next + tf_.b[i + 1] * x - tf_.a[i + 1] * y;
  }
  return y;
}

}  // namespace fivebar
