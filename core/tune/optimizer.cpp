// The tuner (core/tune/optimizer.hpp): objectives, constraints, the evaluation of a set over
// the scenarios, and the search (a log-space grid, then Nelder-Mead restarts from the best few
// grid points). docs/tuning-optimizer.md gives the method and its guarantees.
#include "core/tune/optimizer.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <exception>
#include <mutex>
#include <numeric>
#include <thread>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"
#include "core/params/schema.hpp"
#include "core/sim/simulator.hpp"

namespace fivebar::tune {

namespace {

constexpr std::size_t kMaxExprChars = 512;
constexpr std::size_t kMaxTerms = 16;

std::string metricList() {
  std::string out;
  for (const std::string& n : metricNames()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

bool isMetric(const std::string& n) {
  const auto& m = metricNames();
  return std::find(m.begin(), m.end(), n) != m.end();
}

std::string quotedText(const std::string& s) {
  return "\"" + shortText(s) + "\"";
}

void checkLength(const std::string& expr, const std::string& option) {
  if (expr.size() > kMaxExprChars)
    throw ParamError(option, "at most " + std::to_string(kMaxExprChars) + " characters",
                     std::to_string(expr.size()) + " characters");
}

bool wordChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
}

/// s without its spaces; a space inside a name or a number ("d_max<=1 2") is refused.
std::string withoutSpaces(const std::string& s, const std::string& option) {
  std::string out;
  bool gap = false;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      gap = !out.empty();
      continue;
    }
    if (gap && wordChar(c) && wordChar(out.back()))
      throw ParamError(option, "no space inside a name or a number", quotedText(s));
    gap = false;
    out += c;
  }
  return out;
}

/// A finite number at s[pos...] (std::from_chars); advances pos. nullopt when none.
std::optional<double> numberAt(const std::string& s, std::size_t& pos) {
  if (pos >= s.size()) return std::nullopt;
  const char c = s[pos];
  if (!std::isdigit(static_cast<unsigned char>(c)) && c != '.') return std::nullopt;
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data() + pos, s.data() + s.size(), v);
  if (ec != std::errc() || !std::isfinite(v)) return std::nullopt;
  pos = static_cast<std::size_t>(end - s.data());
  return v;
}

/// An identifier at s[pos...] ([A-Za-z_][A-Za-z0-9_]*); advances pos.
std::string identifierAt(const std::string& s, std::size_t& pos) {
  const std::size_t b = pos;
  while (pos < s.size() && (std::isalnum(static_cast<unsigned char>(s[pos])) || s[pos] == '_'))
    ++pos;
  return s.substr(b, pos - b);
}

/// e without its per-scenario results (a history entry: memory bounded whatever the budget).
TuneEval light(TuneEval e) {
  e.per_scenario = {};
  return e;
}

double merit(const TuneEval& e) {
  return e.feasible ? e.objective : std::numeric_limits<double>::infinity();
}
/// a strictly better than b (feasible first, then the smaller objective).
bool better(const TuneEval& a, const TuneEval& b) {
  return a.feasible && (!b.feasible || a.objective < b.objective);
}

/// Runs fn(i) for i in [0, n) on `threads` threads (the calling one included); the first
/// exception is rethrown after every thread joined.
void parallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& fn) {
  const int t = std::max(
      1,
      std::min<int>(threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()),
                    static_cast<int>(n)));
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex errorMutex;
  const auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        fn(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(errorMutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < t; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

// ---- Nelder-Mead in unit coordinates ----

struct Vertex {
  std::vector<double> u;
  double f = std::numeric_limits<double>::infinity();
};

/// The coefficients (Lagarias et al. 1998's standard choice): reflection, expansion,
/// contraction, shrink.
constexpr double kAlpha = 1.0, kGamma = 2.0, kRho = 0.5, kSigma = 0.5;
/// Restarts of a converged simplex around its best vertex (while each one improves).
constexpr int kSimplexRestarts = 3;

class NelderMead {
 public:
  NelderMead(const std::vector<SearchAxis>& box, const SearchFunction& f, const SearchOptions& o,
             long budget, std::function<void(const TuneEval&)> onEval)
      : box_(box), f_(f), o_(o), budget_(budget), onEval_(std::move(onEval)) {}

  /// Refines from u0 (evaluated already: f0), initial step h; returns the evaluations made.
  std::vector<TuneEval> run(const std::vector<double>& u0, double f0, double h) {
    Vertex best{u0, f0};
    for (int restart = 0; restart <= kSimplexRestarts && !stop_; ++restart) {
      const double before = best.f;
      best = descend(best, restart == 0 ? h : h / (2 << restart));
      if (!(best.f < before) && restart > 0) break;
    }
    return std::move(history_);
  }
  bool cancelled() const { return cancelled_; }
  /// The first best evaluation made (with its per-scenario results), if any.
  const std::optional<TuneEval>& best() const { return best_; }

 private:
  /// The merit at u: +inf outside the box (no evaluation) or when the budget is spent.
  double eval(const std::vector<double>& u) {
    for (double v : u)
      if (!(v >= 0 && v <= 1)) return std::numeric_limits<double>::infinity();
    if (spent_ + std::max<long>(1, o_.cost_per_eval) > budget_ ||
        evals_ >= 1000 * static_cast<long>(u.size() + 1)) {
      stop_ = true;
      return std::numeric_limits<double>::infinity();
    }
    if (o_.cancel && o_.cancel()) {
      stop_ = cancelled_ = true;
      return std::numeric_limits<double>::infinity();
    }
    std::vector<double> x(u.size());
    for (std::size_t i = 0; i < u.size(); ++i) x[i] = box_[i].toX(u[i]);
    TuneEval e = f_(x, o_.cancel);
    ++evals_;
    spent_ += e.runs;
    if (e.cancelled) {
      stop_ = cancelled_ = true;
      return std::numeric_limits<double>::infinity();
    }
    const double m = merit(e);
    if (onEval_) onEval_(e);
    history_.push_back(light(e));
    if (!best_ || better(e, *best_)) best_ = std::move(e);
    return m;
  }

  static std::vector<double> along(const std::vector<double>& c, const std::vector<double>& p,
                                   double t) {  // c + t (p - c)
    std::vector<double> r(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) r[i] = c[i] + t * (p[i] - c[i]);
    return r;
  }

  Vertex descend(const Vertex& start, double h) {
    const std::size_t n = start.u.size();
    std::vector<Vertex> s{start};
    for (std::size_t i = 0; i < n && !stop_; ++i) {
      Vertex v = start;
      v.u[i] += v.u[i] + h <= 1 ? h : -h;
      v.f = eval(v.u);
      s.push_back(std::move(v));
    }
    if (stop_) return bestOf(s);
    for (;;) {
      std::stable_sort(s.begin(), s.end(),
                       [](const Vertex& a, const Vertex& b) { return a.f < b.f; });
      double size = 0;
      for (std::size_t k = 1; k <= n; ++k)
        for (std::size_t i = 0; i < n; ++i) size = std::max(size, std::abs(s[k].u[i] - s[0].u[i]));
      if (size < o_.xtol || stop_) break;
      std::vector<double> c(n, 0.0);
      for (std::size_t k = 0; k < n; ++k)
        for (std::size_t i = 0; i < n; ++i) c[i] += s[k].u[i] / static_cast<double>(n);
      Vertex& w = s[n];
      const Vertex r{along(c, w.u, -kAlpha), 0};
      const double fr = eval(r.u);
      if (fr < s[0].f) {
        std::vector<double> xe = along(c, r.u, kGamma);
        const double fe = eval(xe);
        w = fe < fr ? Vertex{std::move(xe), fe} : Vertex{r.u, fr};
        continue;
      }
      if (fr < s[n - 1].f) {
        w = Vertex{r.u, fr};
        continue;
      }
      if (fr < w.f) {  // outside contraction
        std::vector<double> xc = along(c, r.u, kRho);
        const double fc = eval(xc);
        if (fc <= fr) {
          w = Vertex{std::move(xc), fc};
          continue;
        }
      } else {  // inside contraction
        std::vector<double> xc = along(c, w.u, kRho);
        const double fc = eval(xc);
        if (fc < w.f) {
          w = Vertex{std::move(xc), fc};
          continue;
        }
      }
      for (std::size_t k = 1; k <= n && !stop_; ++k) {  // shrink towards the best
        s[k].u = along(s[0].u, s[k].u, kSigma);
        s[k].f = eval(s[k].u);
      }
    }
    return bestOf(s);
  }

  static Vertex bestOf(const std::vector<Vertex>& s) {
    const Vertex* b = &s.front();
    for (const Vertex& v : s)
      if (v.f < b->f) b = &v;
    return *b;
  }

  const std::vector<SearchAxis>& box_;
  const SearchFunction& f_;
  const SearchOptions& o_;
  long budget_;
  std::function<void(const TuneEval&)> onEval_;
  std::vector<TuneEval> history_;
  std::optional<TuneEval> best_;
  long spent_ = 0, evals_ = 0;
  bool stop_ = false, cancelled_ = false;
};

/// The grid point's digits (first axis outermost).
std::vector<int> digitsOf(std::size_t idx, std::size_t n, int g) {
  std::vector<int> d(n);
  for (std::size_t i = n; i-- > 0;) {
    d[i] = static_cast<int>(idx % static_cast<std::size_t>(g));
    idx /= static_cast<std::size_t>(g);
  }
  return d;
}

double unitOfDigit(int d, int g) {
  return g == 1 ? 0.5 : static_cast<double>(d) / (g - 1);
}

/// Per axis: some grid line along it has two feasible points, and no line's feasible
/// objectives differ (relative 1e-12).
std::vector<bool> flatAxes(const std::vector<TuneEval>& grid, std::size_t n, int g) {
  std::vector<bool> flat(n, false);
  if (g < 2) return flat;
  for (std::size_t a = 0; a < n; ++a) {
    std::size_t stride = 1;
    for (std::size_t i = a + 1; i < n; ++i) stride *= static_cast<std::size_t>(g);
    bool seen = false, changed = false;
    for (std::size_t idx = 0; idx < grid.size() && !changed; ++idx) {
      if (digitsOf(idx, n, g)[a] != 0) continue;
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      int count = 0;
      for (int k = 0; k < g; ++k) {
        const TuneEval& e = grid[idx + static_cast<std::size_t>(k) * stride];
        if (!e.feasible) continue;
        lo = std::min(lo, e.objective);
        hi = std::max(hi, e.objective);
        ++count;
      }
      if (count < 2) continue;
      seen = true;
      changed = hi - lo > 1e-12 * std::max(1.0, std::abs(hi));
    }
    flat[a] = seen && !changed;
  }
  return flat;
}

/// The grid points to refine from: the feasible local minima of the grid (no feasible axis
/// neighbour strictly better), best first, then the other feasible points, best first.
std::vector<std::size_t> refineStarts(const std::vector<TuneEval>& grid, std::size_t n, int g,
                                      int k) {
  std::vector<std::size_t> minima, others;
  for (std::size_t idx = 0; idx < grid.size(); ++idx) {
    if (!grid[idx].feasible) continue;
    const std::vector<int> d = digitsOf(idx, n, g);
    bool local = true;
    std::size_t stride = 1;
    for (std::size_t a = n; a-- > 0 && local;) {
      for (int step : {-1, 1}) {
        const int da = d[a] + step;
        if (da < 0 || da >= g) continue;
        const std::size_t j =
            static_cast<std::size_t>(static_cast<long>(idx) + step * static_cast<long>(stride));
        if (better(grid[j], grid[idx])) local = false;
      }
      stride *= static_cast<std::size_t>(g);
    }
    (local ? minima : others).push_back(idx);
  }
  const auto byObjective = [&](std::size_t a, std::size_t b) {
    return grid[a].objective < grid[b].objective ||
           (grid[a].objective == grid[b].objective && a < b);
  };
  std::sort(minima.begin(), minima.end(), byObjective);
  std::sort(others.begin(), others.end(), byObjective);
  minima.insert(minima.end(), others.begin(), others.end());
  if (minima.size() > static_cast<std::size_t>(k)) minima.resize(static_cast<std::size_t>(k));
  return minima;
}

// ---- the tuner's evaluation ----

struct Prepared {
  std::vector<ScenarioParams> scenarios;
  std::vector<std::string> names;
  bool verdict = false;
};

Prepared prepare(const TuneSpec& s) {
  if (s.over.empty()) throw ParamError("--over", "at least one field", "none");
  if (s.over.size() > static_cast<std::size_t>(kMaxTuneFields))
    throw ParamError("--over", "at most " + std::to_string(kMaxTuneFields) + " fields",
                     std::to_string(s.over.size()) + " fields");
  for (std::size_t i = 0; i < s.over.size(); ++i) {
    const std::string& path = s.over[i];
    if (std::find(s.over.begin(), s.over.begin() + static_cast<long>(i), path) !=
        s.over.begin() + static_cast<long>(i))
      throw ParamError("--over", "each field once", quotedText(path) + " twice");
    const FieldSpec* spec = findFieldSpec(path);
    if (!spec)
      throw ParamError("--over", "a field of the schema (fivebar params --schema)",
                       quotedText(path));
    if (!spec->isNumeric())
      throw ParamError("--over", "a number field or a pair element", quotedText(path),
                       std::string(typeName(spec->type)) + " field");
    try {
      ParamSet probe = s.base;
      setNumber(probe, path, getNumber(s.base, path));
    } catch (const ParamError& e) {
      throw ParamError("--over", "a number field or a pair element such as saturation.u_max[0]",
                       quotedText(path), e.what());
    }
  }
  if (s.objective.terms.empty())
    throw ParamError("--objective", "a metric or a weighted sum of metrics", "none");
  Prepared p;
  if (s.scenarios.empty()) {
    p.scenarios = {withScenarioInlined(s.base).scenario};
    p.names = {s.base.scenario.file.empty() ? name(s.base.scenario.builtin) : s.base.scenario.file};
  } else {
    p.scenarios = s.scenarios;
    for (std::size_t i = 0; i < s.scenarios.size(); ++i)
      p.names.push_back(i < s.scenario_names.size() ? s.scenario_names[i]
                                                    : "scenario " + std::to_string(i + 1));
  }
  for (const Constraint& c : s.constraints)
    if (c.kind == Constraint::Kind::NoLimitCycle) p.verdict = true;
  return p;
}

TuneEval evalPoint(const TuneSpec& s, const Prepared& prep, const std::vector<double>& x,
                   const std::function<bool()>& cancel) {
  if (x.size() != s.over.size())
    throw ParamError("x", std::to_string(s.over.size()) + " values (one per field)",
                     std::to_string(x.size()) + " values");
  TuneEval e;
  e.x = x;
  for (std::size_t k = 0; k < prep.scenarios.size(); ++k) {
    const std::string& sc = prep.names[k];
    ParamSet q = s.base;
    q.scenario = prep.scenarios[k];
    PointResult r;
    try {
      for (std::size_t i = 0; i < x.size(); ++i) setNumber(q, s.over[i], x[i]);
      validate(q);
      EvalOptions eo;
      eo.mode = s.mode;
      eo.plant = s.plant;
      eo.verdict = prep.verdict && k == 0;  // the verdict is the set's, not the scenario's
      eo.cancel = cancel;
      r = evaluateSet(q, eo);
    } catch (const Error& err) {  // refused by a bound (T2 >= T1), or by the workspace
      e.why = err.what();
      return e;
    }
    ++e.runs;
    if (cancel && cancel()) {
      e.cancelled = true;
      return e;
    }
    e.per_scenario.push_back(r);
    const Metrics& m = r.metrics;
    if (m.diverged) {
      e.why = "diverged in " + sc + ": " + m.reason;
      return e;
    }
    double obj = 0;
    for (const auto& [w, metric] : s.objective.terms) {
      const double v = metricValue(m, metric);
      if (!std::isfinite(v)) {
        e.why = metric + " not reached in " + sc;
        return e;
      }
      obj += w * v;
    }
    e.scenario_objective.push_back(obj);
    for (const Constraint& c : s.constraints) {
      if (c.kind == Constraint::Kind::MetricBound) {
        const double v = metricValue(m, c.metric);
        if (!c.holds(v)) {
          e.why = c.text + " violated in " + sc + " (" + c.metric + " = " + numberText(v) + ")";
          return e;
        }
      } else if (c.kind == Constraint::Kind::NoLimitCycle && k == 0 && r.verdict.applicable &&
                 r.verdict.limit_cycle) {
        e.why = "a limit cycle is predicted (harmonic balance, eq. (16): w = " +
                numberText(r.verdict.w) + " rad/s, u^/u_max = " + numberText(r.verdict.uhat_rel) +
                ")";
        return e;
      }
    }
  }
  e.feasible = true;
  e.objective = *std::max_element(e.scenario_objective.begin(), e.scenario_objective.end());
  return e;
}

}  // namespace

// ---- objectives and constraints ----

std::string Objective::text() const {
  std::string out;
  for (const auto& [w, m] : terms) {
    if (!out.empty() && w >= 0) out += "+";
    if (w == -1)
      out += "-";
    else if (w != 1)
      out += numberText(w) + "*";
    out += m;
  }
  return out;
}

Objective parseObjective(const std::string& expr, const std::string& option) {
  checkLength(expr, option);
  const std::string s = withoutSpaces(expr, option);
  const std::string form =
      "a metric (" + metricList() + ") or a weighted sum such as 0.7*cycle_time+300*d_max";
  if (s.empty()) throw ParamError(option, form, "\"\"");
  Objective o;
  std::size_t pos = 0;
  while (pos < s.size()) {
    double sign = 1;
    if (s[pos] == '+' || s[pos] == '-') {
      if (s[pos] == '-') sign = -1;
      ++pos;
    } else if (!o.terms.empty()) {
      throw ParamError(option, form, quotedText(expr), "at character " + std::to_string(pos + 1));
    }
    double weight = sign;
    std::string metric;
    for (bool first = true;; first = false) {
      if (!first) {
        if (pos >= s.size() || s[pos] != '*') break;
        ++pos;
      }
      if (const auto v = numberAt(s, pos)) {
        weight *= *v;
        continue;
      }
      const std::string id = identifierAt(s, pos);
      if (id.empty())
        throw ParamError(option, form, quotedText(expr), "at character " + std::to_string(pos + 1));
      if (!isMetric(id)) throw ParamError(option, "a metric of " + metricList(), quotedText(id));
      if (!metric.empty())
        throw ParamError(option, "one metric per term (a weighted sum)", quotedText(expr));
      metric = id;
    }
    if (metric.empty()) throw ParamError(option, "a metric in every term", quotedText(expr));
    if (!std::isfinite(weight) || weight == 0)
      throw ParamError(option, "a finite nonzero weight", numberText(weight) + " for " + metric);
    o.terms.emplace_back(weight, metric);
    if (o.terms.size() > kMaxTerms)
      throw ParamError(option, "at most " + std::to_string(kMaxTerms) + " terms", quotedText(expr));
  }
  return o;
}

bool Constraint::holds(double v) const {
  if (std::isnan(v)) return false;
  if (less) return strict ? v < bound : v <= bound;
  return strict ? v > bound : v >= bound;
}

Constraint parseConstraint(const std::string& expr, const std::string& option) {
  checkLength(expr, option);
  const std::string form = "METRIC<=VALUE, METRIC>=VALUE (a metric of " + metricList() +
                           "), no_limit_cycle or no_divergence";
  Constraint c;
  c.text = expr;
  std::string key;
  for (char ch : expr) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (std::isspace(u) || ch == '-' || ch == '_') {
      if (!key.empty() && key.back() != '_') key += '_';
    } else {
      key += static_cast<char>(std::tolower(u));
    }
  }
  while (!key.empty() && key.back() == '_') key.pop_back();
  if (key == "no_limit_cycle" || key == "no_predicted_limit_cycle") {
    c.kind = Constraint::Kind::NoLimitCycle;
    return c;
  }
  if (key == "no_divergence") {
    c.kind = Constraint::Kind::NoDivergence;
    return c;
  }
  const std::string s = withoutSpaces(expr, option);
  const std::size_t op = s.find_first_of("<>");
  if (op == std::string::npos || op == 0) throw ParamError(option, form, quotedText(expr));
  c.metric = s.substr(0, op);
  c.less = s[op] == '<';
  std::size_t pos = op + 1;
  if (pos < s.size() && s[pos] == '=')
    ++pos;
  else
    c.strict = true;
  if (!isMetric(c.metric))
    throw ParamError(option, "a metric of " + metricList(), quotedText(c.metric));
  std::size_t numPos = pos;
  double sign = 1;
  if (numPos < s.size() && (s[numPos] == '-' || s[numPos] == '+')) {
    sign = s[numPos] == '-' ? -1 : 1;
    ++numPos;
  }
  const auto v = numberAt(s, numPos);
  if (!v || numPos != s.size())
    throw ParamError(option, "a finite number after " + s.substr(op, pos - op),
                     quotedText(s.substr(pos)));
  c.bound = sign * *v;
  return c;
}

// ---- the search ----

double SearchAxis::toX(double u) const {
  if (u <= 0) return lo;
  if (u >= 1) return hi;
  return log ? lo * std::pow(hi / lo, u) : lo + u * (hi - lo);
}

double SearchAxis::toU(double x) const {
  return log ? std::log(x / lo) / std::log(hi / lo) : (x - lo) / (hi - lo);
}

int defaultGridPerAxis(std::size_t axes) {
  static constexpr int g[] = {21, 9, 5, 4, 3, 3};
  return axes >= 1 && axes <= 6 ? g[axes - 1] : 3;
}

SearchResult minimize(const std::vector<SearchAxis>& box, const SearchFunction& f,
                      const SearchOptions& o) {
  const std::size_t n = box.size();
  if (n == 0 || n > static_cast<std::size_t>(kMaxTuneFields))
    throw ParamError("--over", "1 to " + std::to_string(kMaxTuneFields) + " fields",
                     std::to_string(n));
  for (const SearchAxis& a : box)
    if (!(std::isfinite(a.lo) && std::isfinite(a.hi) && a.lo < a.hi && (!a.log || a.lo > 0)))
      throw ParamError("--box", "finite lo < hi (lo > 0 in log coordinates)",
                       "[" + numberText(a.lo) + ", " + numberText(a.hi) + "]");
  const int g = o.grid_per_axis > 0 ? o.grid_per_axis : defaultGridPerAxis(n);
  double points = 1;
  for (std::size_t i = 0; i < n; ++i) points *= g;
  if (points > static_cast<double>(kMaxGridPoints))
    throw ParamError("--grid", "at most " + std::to_string(kMaxGridPoints) + " points",
                     numberText(points) + " (" + std::to_string(g) + " per axis)");
  if (o.refine_starts < 0 || o.refine_starts > 20)
    throw ParamError("refine_starts", "in [0, 20]", std::to_string(o.refine_starts));
  const long perEval = std::max<long>(1, o.cost_per_eval);
  const long refineBudget = o.refine_budget >= 0 ? o.refine_budget
                                                 : static_cast<long>(o.refine_starts) * 30 *
                                                       static_cast<long>(n + 1) * perEval;

  SearchResult res;
  res.grid_per_axis = g;
  std::mutex mutex;
  TuneEval bestSoFar;
  long costDone = 0;
  const long gridBudget = (static_cast<long>(points) + (o.x0 ? 1 : 0)) * perEval;
  res.budget = gridBudget + refineBudget;
  const auto onEval = [&](const TuneEval& e) {
    const std::lock_guard<std::mutex> lock(mutex);
    costDone += e.runs;
    if (better(e, bestSoFar)) bestSoFar = e;
    if (o.progress) o.progress(costDone, res.budget, bestSoFar);
  };
  const auto cancelled = [&] { return o.cancel && o.cancel(); };

  if (o.x0) {
    if (o.x0->size() != n)
      throw ParamError("x0", std::to_string(n) + " values", std::to_string(o.x0->size()));
    TuneEval e = f(*o.x0, o.cancel);
    if (e.cancelled) {
      res.cancelled = true;
      return res;
    }
    onEval(e);
    res.history.push_back(light(e));
    res.start = std::move(e);
  }

  // The grid (unit coordinates k / (g - 1)), on the thread pool; results in grid order.
  const auto gridSize = static_cast<std::size_t>(points);
  std::vector<TuneEval> grid(gridSize);
  std::vector<char> done(gridSize, 0);
  std::optional<std::size_t> bestIdx;  // the first best grid point, kept whole
  parallelFor(gridSize, o.threads, [&](std::size_t idx) {
    if (cancelled()) return;
    const std::vector<int> d = digitsOf(idx, n, g);
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = box[i].toX(unitOfDigit(d[i], g));
    TuneEval e = f(x, o.cancel);
    if (e.cancelled) return;
    onEval(e);
    grid[idx] = light(e);
    done[idx] = 1;
    const std::lock_guard<std::mutex> lock(mutex);
    if (!bestIdx || better(e, res.best_grid) || (!better(res.best_grid, e) && idx < *bestIdx)) {
      res.best_grid = std::move(e);
      bestIdx = idx;
    }
  });
  for (std::size_t idx = 0; idx < gridSize; ++idx) {
    if (!done[idx]) {
      res.cancelled = true;
      continue;
    }
    res.grid_cost += grid[idx].runs;
    res.history.push_back(grid[idx]);
  }
  res.best = res.best_grid;
  if (res.start && better(*res.start, res.best)) res.best = *res.start;
  if (res.start) res.grid_cost += res.start->runs;
  res.cost = res.grid_cost;
  if (!res.cancelled) {
    res.flat = flatAxes(grid, n, g);
    // The starts: x0 first when it is in the box, feasible and better than every grid point.
    struct Start {
      std::vector<double> u;
      double f;
    };
    std::vector<Start> starts;
    if (res.start && better(*res.start, res.best_grid)) {
      std::vector<double> u(n);
      bool inside = true;
      for (std::size_t i = 0; i < n; ++i) {
        u[i] = box[i].toU((*o.x0)[i]);
        inside = inside && u[i] >= 0 && u[i] <= 1;
      }
      if (inside) starts.push_back({u, merit(*res.start)});
    }
    for (std::size_t idx : refineStarts(grid, n, g, o.refine_starts)) {
      if (starts.size() >= static_cast<std::size_t>(o.refine_starts)) break;
      const std::vector<int> d = digitsOf(idx, n, g);
      std::vector<double> u(n);
      for (std::size_t i = 0; i < n; ++i) u[i] = unitOfDigit(d[i], g);
      starts.push_back({u, merit(grid[idx])});
    }
    // Each start has its own share of the budget, so that the result does not depend on the
    // threads; the histories are appended in start order.
    const double h = g > 1 ? 1.0 / (g - 1) : 0.25;
    std::vector<std::vector<TuneEval>> hist(starts.size());
    std::vector<char> stopped(starts.size(), 0);
    std::vector<std::optional<TuneEval>> bests(starts.size());
    const long share = starts.empty() ? 0 : refineBudget / static_cast<long>(starts.size());
    parallelFor(starts.size(), o.threads, [&](std::size_t k) {
      NelderMead nm(box, f, o, share, onEval);
      hist[k] = nm.run(starts[k].u, starts[k].f, h);
      stopped[k] = nm.cancelled();
      bests[k] = nm.best();
    });
    for (std::size_t k = 0; k < starts.size(); ++k) {
      res.cancelled = res.cancelled || stopped[k];
      for (TuneEval& e : hist[k]) {
        res.cost += e.runs;
        res.history.push_back(std::move(e));
      }
      if (bests[k] && better(*bests[k], res.best)) res.best = std::move(*bests[k]);
    }
  }
  return res;
}

// ---- the tuner ----

SearchAxis searchAxis(const TuneSpec& s, std::size_t i) {
  if (i >= s.over.size())
    throw ParamError("--over", "a field index below " + std::to_string(s.over.size()),
                     std::to_string(i));
  const std::string& path = s.over[i];
  const FieldSpec* spec = findFieldSpec(path);
  if (!spec || !spec->isNumeric())
    throw ParamError("--over", "a number field or a pair element", quotedText(path));
  const double x0 = getNumber(s.base, path);
  const auto tuned = [&](const std::string& p) {
    return std::find(s.over.begin(), s.over.end(), p) != s.over.end();
  };
  if (!s.box.empty()) {
    if (s.box.size() != s.over.size())
      throw ParamError("--box", "one [lo, hi] per field (" + std::to_string(s.over.size()) + ")",
                       std::to_string(s.box.size()));
    const auto [lo, hi] = s.box[i];
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi))
      throw ParamError("--box " + path, "finite lo < hi", numberText(lo) + ", " + numberText(hi));
    if (lo < spec->lo || hi > spec->hi)
      throw ParamError("--box " + path, spec->boundText() + " (the schema's bounds)",
                       "[" + numberText(lo) + ", " + numberText(hi) + "]");
    return {lo, hi, lo > 0};
  }
  double lo = spec->lo, hi = spec->hi;
  // A cross bound against a field not tuned is a fixed bound here (T2 < T1 with T1 fixed).
  for (const CrossBound& c : spec->cross)
    if (!tuned(c.other)) hi = std::min(hi, getNumber(s.base, c.other));
  for (const FieldSpec* other : schemaFields())
    for (const CrossBound& c : other->cross)
      if (c.other == path && !tuned(other->path) && other->isNumeric() &&
          other->path.find('[') == std::string::npos)
        lo = std::max(lo, getNumber(s.base, other->path));
  constexpr double kDecades = 1e4, kAround = 100;
  SearchAxis a;
  if (lo > 0 && std::isfinite(hi) && hi / lo <= kDecades) {
    a = {lo, hi, true};
  } else if (x0 > 0 && lo >= 0) {
    a = {std::max(lo, x0 / kAround), std::min(hi, x0 * kAround), true};
  } else {
    const double w = x0 != 0 ? 10 * std::abs(x0) : 1.0;
    a = {std::isfinite(lo) && hi - lo <= 2 * w ? lo : std::max(lo, x0 - w),
         std::isfinite(hi) && hi - lo <= 2 * w ? hi : std::min(hi, x0 + w), false};
  }
  if (!(a.lo < a.hi) || !std::isfinite(a.lo) || !std::isfinite(a.hi))
    throw ParamError("--box " + path, "a search interval of positive width",
                     "[" + numberText(a.lo) + ", " + numberText(a.hi) + "]",
                     "bounded by the fields not tuned");
  return a;
}

TuneEval evaluateTune(const TuneSpec& s, const std::vector<double>& x) {
  const Prepared prep = prepare(s);
  return evalPoint(s, prep, x, {});
}

TuneResult runTune(const TuneSpec& s, const TuneCallbacks& cb, int threads) {
  const Prepared prep = prepare(s);
  // A scenario that the workspace refuses is bad input, not an infeasible point.
  for (std::size_t k = 0; k < prep.scenarios.size(); ++k) {
    ParamSet q = s.base;
    q.scenario = prep.scenarios[k];
    try {
      const Simulation probe(q, s.mode, s.plant);
    } catch (const ParamError& e) {
      throw ParamError("--scenarios", "a scenario the start set can run", quotedText(prep.names[k]),
                       e.what());
    }
  }
  const std::size_t n = s.over.size();
  const long nscen = static_cast<long>(prep.scenarios.size());
  std::vector<SearchAxis> box;
  std::vector<double> x0;
  for (std::size_t i = 0; i < n; ++i) {
    box.push_back(searchAxis(s, i));
    x0.push_back(getNumber(s.base, s.over[i]));
  }
  SearchOptions o;
  o.grid_per_axis = s.grid_per_axis;
  o.refine_starts = s.refine_starts;
  o.cost_per_eval = nscen;
  o.threads = threads;
  o.x0 = x0;
  o.cancel = cb.cancel;
  const int g = s.grid_per_axis > 0 ? s.grid_per_axis : defaultGridPerAxis(n);
  if (s.grid_per_axis < 0 || g < 1 || g > 1000)
    throw ParamError("--grid", "in [1, 1000] points per axis (0: default)",
                     std::to_string(s.grid_per_axis));
  const double gridRuns =
      (std::pow(static_cast<double>(g), static_cast<double>(n)) + 1) * static_cast<double>(nscen);
  if (gridRuns > static_cast<double>(kMaxTuneRuns))
    throw ParamError("--grid",
                     "at most " + std::to_string(kMaxTuneRuns) + " runs (grid points x scenarios)",
                     numberText(gridRuns));
  if (s.max_runs < 0 || s.max_runs > kMaxTuneRuns)
    throw ParamError("--max-runs", "in [0, " + std::to_string(kMaxTuneRuns) + "] (0: default)",
                     std::to_string(s.max_runs));
  if (s.max_runs > 0) {
    // Reserve: the runs of the flat fields' put-back (one point).
    const double need = gridRuns + static_cast<double>(nscen);
    if (static_cast<double>(s.max_runs) < need)
      throw ParamError("--max-runs",
                       ">= " + numberText(need) + " (the start set, the " + std::to_string(g) +
                           "^" + std::to_string(n) + " grid and one more point, times " +
                           std::to_string(nscen) + " scenarios)",
                       std::to_string(s.max_runs));
    o.refine_budget = s.max_runs - static_cast<long>(need);
  }
  if (cb.progress)
    o.progress = [&cb, nscen](long done, long budget, const TuneEval& best) {
      cb.progress(done, budget + nscen, best);  // + the flat fields' put-back
    };
  const SearchFunction f = [&](const std::vector<double>& x, const std::function<bool()>& c) {
    return evalPoint(s, prep, x, c);
  };
  SearchResult sr = minimize(box, f, o);

  TuneResult r;
  r.budget = sr.budget + nscen;
  r.optimum = sr.best;
  r.start = sr.start.value_or(TuneEval{});
  r.best_grid = sr.best_grid;
  r.runs = sr.cost;
  r.grid_runs = sr.grid_cost;
  r.cancelled = sr.cancelled;
  r.grid_per_axis = sr.grid_per_axis;
  r.flat = sr.flat;
  r.history = std::move(sr.history);
  for (const SearchAxis& a : box) {
    r.box.emplace_back(a.lo, a.hi);
    r.log_axis.push_back(a.log);
  }
  // A flat field (no grid line along it changed the objective) goes back to its start value
  // when the optimum stays feasible and no worse there: the result then changes only what
  // matters.
  if (!r.cancelled && r.optimum.feasible) {
    std::vector<double> back = r.optimum.x;
    bool differs = false;
    for (std::size_t i = 0; i < n; ++i)
      if (i < r.flat.size() && r.flat[i] && back[i] != x0[i]) {
        back[i] = x0[i];
        differs = true;
      }
    if (differs) {
      TuneEval e = evalPoint(s, prep, back, cb.cancel);
      if (!e.cancelled) {
        r.runs += e.runs;
        r.history.push_back(light(e));
        if (e.feasible && e.objective <= r.optimum.objective) r.optimum = std::move(e);
        if (cb.progress) cb.progress(r.runs, r.budget, r.optimum);
      }
    }
  }
  r.best = s.base;  // no feasible point: the start set, unchanged
  if (r.optimum.feasible && r.optimum.x.size() == n)
    for (std::size_t i = 0; i < n; ++i) setNumber(r.best, s.over[i], r.optimum.x[i]);
  return r;
}

}  // namespace fivebar::tune
