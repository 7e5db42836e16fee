#include "core/analysis/numerics.hpp"

#include <algorithm>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace fivebar::analysis {

StateSpace toStateSpace(const Tf& g) {
  const int n = g.den.degree(), m = g.num.degree();
  if (g.den.c.empty() || g.den.c[n] == 0.0)
    throw std::invalid_argument("toStateSpace: zero denominator");
  if (m > n) throw std::invalid_argument("toStateSpace: improper transfer function " + g.str());
  const double an = g.den.c[n];
  const auto num = [&](int i) {
    return i < static_cast<int>(g.num.c.size()) ? g.num.c[i] / an : 0.0;
  };
  StateSpace ss;
  ss.D = m == n ? num(n) : 0.0;
  ss.A = Eigen::MatrixXd::Zero(n, n);
  ss.B = Eigen::VectorXd::Zero(n);
  ss.C = Eigen::RowVectorXd::Zero(n);
  for (int i = 0; i + 1 < n; ++i) ss.A(i, i + 1) = 1.0;
  for (int i = 0; i < n; ++i) {
    const double ai = g.den.c[i] / an;
    ss.A(n - 1, i) = -ai;
    ss.C(i) = num(i) - ss.D * ai;  // strictly proper remainder
  }
  if (n > 0) ss.B(n - 1) = 1.0;
  return ss;
}

Eigen::MatrixXd expm(const Eigen::MatrixXd& M) {
  const long n = M.rows();
  const double norm = M.cwiseAbs().rowwise().sum().maxCoeff();
  int s = 0;
  if (norm > 0.25) s = static_cast<int>(std::ceil(std::log2(norm / 0.25)));
  const Eigen::MatrixXd X = M / std::ldexp(1.0, s);
  Eigen::MatrixXd E = Eigen::MatrixXd::Identity(n, n), term = Eigen::MatrixXd::Identity(n, n);
  for (int k = 1; k <= 24; ++k) {  // ||X|| <= 1/4: the remainder after 24 terms is < 1e-30
    term = term * X / static_cast<double>(k);
    E += term;
  }
  for (int i = 0; i < s; ++i) E = E * E;
  return E;
}

std::vector<cplx> poles(const Tf& g) {
  const StateSpace ss = toStateSpace(Tf{Poly{1.0}, g.den});
  std::vector<cplx> p;
  if (ss.order() == 0) return p;
  Eigen::EigenSolver<Eigen::MatrixXd> es(ss.A, false);
  for (int i = 0; i < ss.order(); ++i) p.push_back(es.eigenvalues()(i));
  return p;
}

DiscreteTf zoh(const Tf& g, double Ts) {
  const StateSpace ss = toStateSpace(g);
  const int n = ss.order();
  DiscreteTf d;
  d.Ts = Ts;
  if (n == 0) {
    d.b = {ss.D};
    d.a = {1.0};
    return d;
  }
  // exp([[A, B], [0, 0]] Ts) = [[Phi, Gamma], [0, 1]]
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = ss.A * Ts;
  M.topRightCorner(n, 1) = ss.B * Ts;
  const Eigen::MatrixXd E = expm(M);
  const Eigen::MatrixXd Phi = E.topLeftCorner(n, n);
  const Eigen::VectorXd Gam = E.topRightCorner(n, 1);
  // Faddeev-LeVerrier: det(zI - Phi) = sum_k c_k z^k (c_n = 1), adj(zI - Phi) = sum_k M_k z^(n-k).
  std::vector<double> c(n + 1, 0.0);
  c[n] = 1.0;
  std::vector<double> cmg(n + 1, 0.0);  // C M_k Gamma
  Eigen::MatrixXd Mk = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k <= n; ++k) {
    Mk = Phi * Mk + c[n - k + 1] * Eigen::MatrixXd::Identity(n, n);
    cmg[k] = (ss.C * Mk * Gam)(0, 0);
    c[n - k] = -(Phi * Mk).trace() / k;
  }
  // In z^-1 (divide by z^n): a_j = c_(n-j), b_j = C M_j Gamma + D c_(n-j), b_0 = D.
  d.a.resize(n + 1);
  d.b.resize(n + 1);
  for (int j = 0; j <= n; ++j) {
    d.a[j] = c[n - j];
    d.b[j] = (j > 0 ? cmg[j] : 0.0) + ss.D * c[n - j];
  }
  return d;
}

double l1Norm(const Tf& g) {
  const StateSpace ss = toStateSpace(g);
  const int n = ss.order();
  if (n == 0) return std::abs(ss.D);
  double fast = 0, slow = std::numeric_limits<double>::infinity(),
         period = std::numeric_limits<double>::infinity();
  for (const cplx& p : poles(g)) {
    if (!(p.real() < 0)) return std::numeric_limits<double>::infinity();
    fast = std::max(fast, std::abs(p));
    slow = std::min(slow, -p.real());
    if (std::abs(p.imag()) > 0)
      period = std::min(period, 2 * std::numbers::pi / std::abs(p.imag()));
  }
  const double horizon = 40.0 / slow;
  // Simpson's error per unit time is ~ (dt/tau)^4/180 of |h|: dt = tau/16 gives ~1e-7.
  double dt = std::min(1.0 / fast, period) / 16.0;
  long steps = static_cast<long>(std::ceil(horizon / dt));
  constexpr long kMaxSteps = 1L << 20;
  if (steps > kMaxSteps) {
    steps = kMaxSteps;
    dt = horizon / static_cast<double>(steps);
  }
  if (steps % 2) ++steps;  // Simpson pairs
  // Fixed-capacity matrices: no heap traffic in the stepping loop.
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>;
  using Row = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 8>;
  if (n > 8) throw std::invalid_argument("l1Norm: order above 8");
  const Mat Phi = expm(ss.A * dt);
  constexpr int kSub = 64;  // sub-steps of an interval where h changes sign (the kink of |h|)
  const Mat PhiSub = expm(ss.A * (dt / kSub));
  const Row C = ss.C;
  const auto out = [&](const Vec& x) { return C.dot(x.transpose()); };
  // |h| over [t, t + dt] where h changes sign: sub-steps, trapezoids, the one with the sign
  // change split at the linear interpolate of the zero.
  const auto kinked = [&](Vec x) {
    const double hs = dt / kSub;
    double acc = 0, a = out(x);
    for (int i = 0; i < kSub; ++i) {
      x = PhiSub * x;
      const double b = out(x);
      const double fa = std::abs(a), fb = std::abs(b);
      acc += a * b < 0 ? 0.5 * hs * (fa * fa + fb * fb) / (fa + fb) : 0.5 * hs * (fa + fb);
      a = b;
    }
    return acc;
  };
  Vec x = ss.B;  // impulse: x(0+) = B
  double sum = 0, h0 = out(x);
  for (long k = 0; k < steps; k += 2) {
    const Vec x0 = x;
    x = Phi * x;
    const Vec x1 = x;
    const double h1 = out(x);
    x = Phi * x;
    const double h2 = out(x);
    if (h0 * h1 >= 0 && h1 * h2 >= 0) {
      sum += dt / 3.0 * (std::abs(h0) + 4 * std::abs(h1) + std::abs(h2));  // Simpson
    } else {
      sum += kinked(x0) + kinked(x1);
    }
    h0 = h2;
  }
  return sum + std::abs(ss.D);
}

double bisectRoot(const std::function<double(double)>& g, double a, double b, bool logScale) {
  const bool lg = logScale && a > 0 && b > 0;
  double ga = g(a);
  if (ga == 0) return a;
  if (g(b) == 0) return b;
  for (int i = 0; i < 200 && std::abs(b - a) > 1e-14 * std::abs(b); ++i) {
    const double m = lg ? std::sqrt(a * b) : 0.5 * (a + b);
    const double gm = g(m);
    if (gm == 0) return m;
    if ((gm < 0) == (ga < 0)) {
      a = m;
      ga = gm;
    } else {
      b = m;
    }
  }
  return lg ? std::sqrt(a * b) : 0.5 * (a + b);
}

double goldenMin(const std::function<double(double)>& g, double a, double b, int iterations) {
  const bool lg = a > 0 && b > 0;
  double lo = lg ? std::log(a) : a, hi = lg ? std::log(b) : b;
  const auto at = [&](double t) { return g(lg ? std::exp(t) : t); };
  const double r = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
  double f1 = at(x1), f2 = at(x2);
  for (int i = 0; i < iterations; ++i) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - r * (hi - lo);
      f1 = at(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + r * (hi - lo);
      f2 = at(x2);
    }
  }
  const double t = f1 <= f2 ? x1 : x2;
  return lg ? std::exp(t) : t;
}

namespace {

struct Refiner {
  const std::function<cplx(double)>& f;
  const GridSettings& s;
  double cosBend;
  std::vector<double>& w;
  std::vector<cplx>& v;

  // Appends the interior points of (a, b) and then b.
  void run(double a, cplx fa, double b, cplx fb, int depth) {
    const double m = std::sqrt(a * b);
    const cplx fm = f(m);
    const cplx c1 = fm - fa, c2 = fb - fm;
    const double n1 = fastAbs(c1), n2 = fastAbs(c2);
    // cos of the turn between the chords (1 when one of them vanishes)
    const double cosTurn =
        (n1 > 0 && n2 > 0) ? (c1.real() * c2.real() + c1.imag() * c2.imag()) / (n1 * n2) : 1.0;
    const double scale = std::max(std::min(fastAbs(fa), fastAbs(fb)), s.floor);
    const bool refine =
        depth < s.max_depth && (cosTurn < cosBend || fastAbs(fb - fa) > s.max_rel_step * scale);
    if (refine) {
      run(a, fa, m, fm, depth + 1);
      run(m, fm, b, fb, depth + 1);
    } else {
      w.push_back(m);
      v.push_back(fm);
      w.push_back(b);
      v.push_back(fb);
    }
  }
};

}  // namespace

void adaptiveGrid(const std::function<cplx(double)>& f, double w0, double w1, const GridSettings& s,
                  std::vector<double>& w, std::vector<cplx>& v) {
  if (!(w0 > 0) || !(w1 > w0)) throw std::invalid_argument("adaptiveGrid: need 0 < w0 < w1");
  const double decades = std::log10(w1 / w0);
  const int n = std::max(2, static_cast<int>(std::ceil(decades * s.per_decade)));
  Refiner r{f, s, std::cos(s.max_bend_deg * std::numbers::pi / 180.0), w, v};
  double a = w0;
  cplx fa = f(a);
  w.push_back(a);
  v.push_back(fa);
  for (int i = 1; i <= n; ++i) {
    const double b = i == n ? w1 : w0 * std::pow(w1 / w0, static_cast<double>(i) / n);
    const cplx fb = f(b);
    r.run(a, fa, b, fb, 0);
    a = b;
    fa = fb;
  }
}

}  // namespace fivebar::analysis
