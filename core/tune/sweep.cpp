// Parameter sweeps (core/tune/sweep.hpp): the grid, the thread pool, the files and the merge of
// shards. The columns and the file formats are those of docs/tuning.md.
#include "core/tune/sweep.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "core/common/canonical_json_text.hpp"
#include "core/common/error.hpp"
#include "core/common/sha256.hpp"
#include "core/io/read_file.hpp"
#include "core/params/param_json.hpp"
#include "core/params/schema.hpp"

namespace fivebar::tune {

namespace {

constexpr const char* kFormat = "fivebar-sweep";
constexpr int kVersion = 1;

std::optional<double> parseDouble(std::string_view s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
    return std::nullopt;
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == sep)
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

/// "text" (shortened) for a message.
std::string inQuotes(const std::string& s) {
  std::string q;
  q.reserve(s.size() + 2);
  q += '"';
  q += shortText(s);
  q += '"';
  return q;
}

/// The number as the files write it: shortest round-trip text; empty for NaN (not reached, not
/// computed, not applicable).
std::string num(double v) {
  return std::isfinite(v) ? numberText(v) : std::string();
}

}  // namespace

// ---- axes ----------------------------------------------------------------------------------

SweepAxis parseSweepAxis(const std::string& spec, const std::string& option) {
  const std::string form = "PATH=LO:HI:N[:log]";
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) throw ParamError(option, form, inQuotes(spec));
  SweepAxis a;
  a.path = spec.substr(0, eq);
  const FieldSpec* f = findFieldSpec(a.path);
  if (!f) throw ParamError(option, "a field of the schema", inQuotes(a.path));
  if (!f->isNumeric())
    throw ParamError(option, "a numeric field (a number or a pair element)",
                     "\"" + shortText(a.path) + "\" (" + typeName(f->type) + ")");
  try {
    (void)getNumber(ParamSet{}, a.path);  // a pair without its index, an index out of range
  } catch (const ParamError& e) {
    throw ParamError(option, "a numeric field (a number or a pair element)", inQuotes(a.path),
                     e.what());
  }
  const std::vector<std::string> parts = split(spec.substr(eq + 1), ':');
  if (parts.size() < 3 || parts.size() > 4 || (parts.size() == 4 && parts[3] != "log"))
    throw ParamError(option, form, inQuotes(spec));
  const auto lo = parseDouble(parts[0]), hi = parseDouble(parts[1]);
  if (!lo) throw ParamError(option + " " + a.path + " LO", "a finite number", inQuotes(parts[0]));
  if (!hi) throw ParamError(option + " " + a.path + " HI", "a finite number", inQuotes(parts[1]));
  int n = 0;
  const auto r = std::from_chars(parts[2].data(), parts[2].data() + parts[2].size(), n);
  if (parts[2].empty() || r.ec != std::errc() || r.ptr != parts[2].data() + parts[2].size() ||
      n < 1 || n > kMaxAxisPoints)
    throw ParamError(option + " " + a.path + " N",
                     "an integer in [1, " + std::to_string(kMaxAxisPoints) + "]",
                     inQuotes(parts[2]));
  a.lo = *lo;
  a.hi = *hi;
  a.n = n;
  a.log = parts.size() == 4;
  if (!f->inBounds(a.lo))
    throw ParamError(option + " " + a.path + " LO", f->boundText(), numberText(a.lo));
  if (!f->inBounds(a.hi))
    throw ParamError(option + " " + a.path + " HI", f->boundText(), numberText(a.hi));
  if (a.lo > a.hi)
    throw ParamError(option + " " + a.path + " HI", ">= LO (" + numberText(a.lo) + ")",
                     numberText(a.hi));
  if (a.log && a.lo <= 0)
    throw ParamError(option + " " + a.path + " LO", "> 0 with :log", numberText(a.lo));
  return a;
}

std::vector<double> SweepAxis::values() const {
  std::vector<double> v(static_cast<std::size_t>(std::max(n, 1)));
  v.front() = lo;
  if (n < 2) return v;
  const double span = log ? std::log(hi) - std::log(lo) : hi - lo;
  for (int i = 1; i + 1 < n; ++i) {
    const double t = static_cast<double>(i) / (n - 1);
    const double x = log ? std::exp(std::log(lo) + span * t) : lo + span * t;
    v[static_cast<std::size_t>(i)] = std::clamp(x, lo, hi);  // rounding never leaves [lo, hi]
  }
  v.back() = hi;
  return v;
}

// ---- points --------------------------------------------------------------------------------

ParamSet pointParams(const SweepSpec& s, const std::vector<double>& values) {
  if (values.size() != s.axes.size())
    throw Error("pointParams: " + std::to_string(values.size()) + " values for " +
                std::to_string(s.axes.size()) + " axes");
  ParamSet p = s.base;
  for (std::size_t i = 0; i < values.size(); ++i) setNumber(p, s.axes[i].path, values[i]);
  validate(p);
  return p;
}

namespace {

/// The values of every axis, and the point of a grid index (first axis outermost).
struct Grid {
  std::vector<std::vector<double>> values;
  std::size_t points = 1;
  explicit Grid(const std::vector<SweepAxis>& axes) {
    for (const SweepAxis& a : axes) {
      values.push_back(a.values());
      points *= values.back().size();
    }
  }
  std::vector<double> at(std::size_t index) const {
    std::vector<double> v(values.size());
    for (std::size_t i = values.size(); i-- > 0;) {
      v[i] = values[i][index % values[i].size()];
      index /= values[i].size();
    }
    return v;
  }
};

std::vector<AwMode> modesOf(const SweepSpec& s) {
  return s.modes.empty() ? std::vector<AwMode>{s.base.anti_windup.mode} : s.modes;
}

void checkSpec(const SweepSpec& s) {
  if (s.axes.empty() || s.axes.size() > 2)
    throw ParamError("--vary", "1 or 2 axes", std::to_string(s.axes.size()));
  if (s.axes.size() == 2 && s.axes[0].path == s.axes[1].path)
    throw ParamError("--vary", "two different paths", "\"" + s.axes[0].path + "\" twice");
  for (const SweepAxis& a : s.axes) {
    if (a.n < 1 || a.n > kMaxAxisPoints)
      throw ParamError("--vary " + a.path + " N",
                       "an integer in [1, " + std::to_string(kMaxAxisPoints) + "]",
                       std::to_string(a.n));
    (void)getNumber(s.base, a.path);  // the path exists in this set (list indices)
    if (s.metric == SweepMetric::MaxOverload && a.path == "scenario.speed_factor")
      throw ParamError("--vary", "not scenario.speed_factor with --metric max_overload",
                       "\"" + a.path + "\"", "the overload map bisects on the speed factor");
  }
  std::set<AwMode> seen;
  for (AwMode m : s.modes)
    if (!seen.insert(m).second) throw ParamError("--mode", "each mode once", name(m) + " twice");
  const double runs = static_cast<double>(Grid(s.axes).points) * modesOf(s).size();
  if (runs > static_cast<double>(kMaxSweepRuns))
    throw ParamError("--vary",
                     "at most " + std::to_string(kMaxSweepRuns) + " runs (points x modes)",
                     numberText(runs));
  if (s.shard_n < 1 || s.shard_k < 0 || s.shard_k >= s.shard_n)
    throw ParamError("--shard", "K/N with 0 <= K < N",
                     std::to_string(s.shard_k) + "/" + std::to_string(s.shard_n));
  if (s.metric == SweepMetric::MaxOverload) {
    const FieldSpec* f = findFieldSpec("scenario.speed_factor");
    const OverloadSearch& o = s.overload;
    if (!(f->inBounds(o.lo) && f->inBounds(o.hi) && o.lo < o.hi))
      throw ParamError("overload range", "lo < hi, both " + f->boundText(),
                       numberText(o.lo) + ":" + numberText(o.hi));
    if (!(o.rel_tol >= 1e-6 && o.rel_tol <= 1))
      throw ParamError("overload tolerance", "in [1e-06, 1]", numberText(o.rel_tol));
  }
}

}  // namespace

std::string sweepHash(const SweepSpec& s) {
  nlohmann::json axes = nlohmann::json::array();
  for (const SweepAxis& a : s.axes)
    axes.push_back({{"path", a.path}, {"lo", a.lo}, {"hi", a.hi}, {"n", a.n}, {"log", a.log}});
  nlohmann::json modes = nlohmann::json::array();
  for (AwMode m : modesOf(s)) modes.push_back(name(m));
  nlohmann::json j{{"format", "fivebar-sweep-definition"},
                   {"version", kVersion},
                   {"axes", axes},
                   {"modes", modes},
                   {"plant", s.plant ? nlohmann::json(name(*s.plant)) : nlohmann::json(nullptr)},
                   {"verdict", s.verdict},
                   {"metric", s.metric == SweepMetric::MaxOverload ? "max_overload" : "run"},
                   {"params_hash", paramsHash(s.base)}};
  if (s.metric == SweepMetric::MaxOverload)
    j["overload"] = {{"lo", s.overload.lo}, {"hi", s.overload.hi}, {"rel_tol", s.overload.rel_tol}};
  return sha256Hex(canonicalJsonText(j));
}

// ---- the pool ------------------------------------------------------------------------------

SweepResult runSweep(const SweepSpec& s, const SweepCallbacks& cb, int threads) {
  checkSpec(s);
  validate(s.base);
  const Grid grid(s.axes);
  const std::vector<AwMode> modes = modesOf(s);
  SweepResult res;
  for (const SweepAxis& a : s.axes) res.paths.push_back(a.path);
  res.points = grid.points;
  res.definition_hash = sweepHash(s);
  res.shard_k = s.shard_k;
  res.shard_n = s.shard_n;
  res.verdict = s.verdict;
  res.metric = s.metric;

  // The shard's points, and one task per point and mode.
  std::vector<std::size_t> points;
  for (std::size_t i = static_cast<std::size_t>(s.shard_k); i < grid.points;
       i += static_cast<std::size_t>(s.shard_n))
    points.push_back(i);
  const std::size_t nm = modes.size(), tasks = points.size() * nm;
  enum : unsigned char { kPending, kDone, kSkipped };
  std::vector<unsigned char> state(tasks, kPending);
  std::vector<std::string> why(tasks);  // a skipped run's reason (each task writes its own)
  std::vector<SweepRow> rows(tasks);

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex cbMutex;  // serializes the callbacks
  std::size_t done = 0;
  std::exception_ptr failure;

  const auto worker = [&] {
    bool stopped = false;  // this thread's cancel callback said stop during the current task
    EvalOptions eo;
    eo.plant = s.plant;
    eo.verdict = s.verdict;
    eo.metric = s.metric;
    eo.overload = s.overload;
    eo.cancel = [&] {
      if (!stop.load(std::memory_order_relaxed) && cb.cancel) {
        const std::lock_guard<std::mutex> l(cbMutex);
        if (cb.cancel()) stop = true;
      }
      if (stop.load(std::memory_order_relaxed)) stopped = true;
      return stopped;
    };
    for (;;) {
      const std::size_t t = next.fetch_add(1);
      if (t >= tasks || stop.load()) return;
      const std::size_t pi = t / nm, mi = t % nm;
      SweepRow& row = rows[t];
      row.index = points[pi];
      row.values = grid.at(row.index);
      row.mode = modes[mi];
      stopped = false;
      try {
        ParamSet p = pointParams(s, row.values);
        eo.mode = row.mode;
        row.result = evaluateSet(p, eo);
        row.result.metrics.parts.clear();  // not a column: the rows stay small
        state[t] = stopped ? kPending : kDone;
      } catch (const ParamError& e) {
        // A cross-field bound (T2 < T1; the static bounds are the axes'), or a point that the
        // simulation refuses (the scenario leaves this robot's workspace): left out, counted.
        state[t] = kSkipped;
        why[t] = e.what();
      } catch (const KinematicsError& e) {
        // A robot the plant cannot assemble at this point (a rod length swept on the Bullet
        // plant: rods aligned): the point is refused as the tuner refuses it, not the sweep.
        state[t] = kSkipped;
        why[t] = e.what();
      } catch (...) {
        const std::lock_guard<std::mutex> l(cbMutex);
        if (!failure) failure = std::current_exception();
        stop = true;
        return;
      }
      if (state[t] != kPending) {
        const std::lock_guard<std::mutex> l(cbMutex);
        ++done;
        if (cb.progress) cb.progress(done, tasks);
      }
    }
  };
  int nt =
      threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  nt = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(nt), std::max<std::size_t>(tasks, 1)));
  std::vector<std::thread> pool;
  for (int i = 1; i < nt; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);

  res.cancelled = stop.load();
  for (std::size_t pi = 0; pi < points.size(); ++pi) {
    bool skipped = false;
    std::string reason;
    for (std::size_t mi = 0; mi < nm; ++mi) {
      const std::size_t t = pi * nm + mi;
      if (state[t] == kSkipped) {
        if (!skipped && nm > 1) reason = std::string(name(modes[mi])) + ": ";
        if (!skipped) reason += why[t];
        skipped = true;
      }
      if (state[t] == kDone) res.rows.push_back(std::move(rows[t]));
    }
    if (skipped) {
      ++res.skipped;
      if (res.skipped_why.size() < kMaxSkippedWhy)
        res.skipped_why.push_back("point " + std::to_string(points[pi]) + ": " + reason);
    }
  }
  return res;
}

// ---- files ---------------------------------------------------------------------------------

std::vector<std::string> sweepColumns(const SweepResult& r) {
  std::vector<std::string> c{"point"};
  c.insert(c.end(), r.paths.begin(), r.paths.end());
  for (const char* n : {"mode", "d_max", "area", "d_lat_max", "dxd_max", "delta_max", "u_peak",
                        "cycle_time", "t_sat", "overshoot", "samples", "diverged", "reason",
                        "t_diverged", "limit_cycle", "lc_w", "lc_uhat_rel", "lc_margin"})
    c.emplace_back(n);
  if (r.metric == SweepMetric::MaxOverload) c.emplace_back("max_overload");
  return c;
}

namespace {

/// A row's cells as text: "" for a value that is not there (a diverged run's metrics, a cycle
/// that never ended, no verdict). Numbers in shortest round-trip form.
std::vector<std::string> cells(const SweepResult& r, const SweepRow& row) {
  const Metrics& m = row.result.metrics;
  const LimitCycleVerdict& v = row.result.verdict;
  std::vector<std::string> c{std::to_string(row.index)};
  for (double x : row.values) c.push_back(num(x));
  c.push_back(name(row.mode));
  if (m.diverged) {
    c.insert(c.end(), 9, std::string());
  } else {
    for (double x : {m.d_max, m.area, m.d_lat_max, m.dxd_max, m.delta_max, m.u_max_abs,
                     m.cycle_time, m.t_sat, m.overshoot})
      c.push_back(num(x));
  }
  c.push_back(std::to_string(row.result.samples));
  c.push_back(m.diverged ? "1" : "0");
  c.push_back(m.diverged ? m.reason : std::string());
  c.push_back(m.diverged ? num(m.t_diverged) : std::string());
  const bool hasVerdict = r.verdict && v.applicable;
  c.push_back(hasVerdict ? (v.limit_cycle ? "1" : "0") : std::string());
  c.push_back(hasVerdict ? num(v.w) : std::string());
  c.push_back(hasVerdict ? num(v.uhat_rel) : std::string());
  c.push_back(hasVerdict ? num(v.margin) : std::string());
  if (r.metric == SweepMetric::MaxOverload) c.push_back(num(row.result.max_overload));
  return c;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += '"';
    q += ch;
  }
  return q + "\"";
}

std::string csvLine(const std::vector<std::string>& cs) {
  std::string line;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    if (i) line += ',';
    line += csvField(cs[i]);
  }
  return line + "\n";
}

std::string metricName(SweepMetric m) {
  return m == SweepMetric::MaxOverload ? "max_overload" : "run";
}

/// Single-line text for a CSV comment.
std::string oneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

std::string csvHead(const SweepResult& r) {
  std::string h = "# " + std::string(kFormat) + " " + std::to_string(kVersion) + "\n";
  h += "# definition_hash " + r.definition_hash + "\n";
  h += "# shard " + std::to_string(r.shard_k) + "/" + std::to_string(r.shard_n) + "\n";
  h += "# points " + std::to_string(r.points) + "\n";
  h += "# skipped " + std::to_string(r.skipped) + "\n";
  for (const std::string& w : r.skipped_why) h += "# skipped_why " + oneLine(w) + "\n";
  h += "# metric " + metricName(r.metric) + "\n";
  h += std::string("# verdict ") + (r.verdict ? "1" : "0") + "\n";
  h += std::string("# cancelled ") + (r.cancelled ? "1" : "0") + "\n";
  return h + csvLine(sweepColumns(r));
}

nlohmann::json jsonHead(const SweepResult& r) {
  return {{"format", kFormat},
          {"version", kVersion},
          {"definition_hash", r.definition_hash},
          {"shard", {{"k", r.shard_k}, {"n", r.shard_n}}},
          {"points", r.points},
          {"skipped", r.skipped},
          {"skipped_why", r.skipped_why},
          {"metric", metricName(r.metric)},
          {"verdict", r.verdict},
          {"cancelled", r.cancelled},
          {"paths", r.paths},
          {"columns", sweepColumns(r)}};
}

/// A row as a JSON object keyed by the columns: numbers, null for an empty cell, booleans for
/// diverged and limit_cycle, the mode and reason as strings.
nlohmann::json jsonRow(const SweepResult& r, const SweepRow& row,
                       const std::vector<std::string>& cols) {
  const std::vector<std::string> c = cells(r, row);
  nlohmann::json o = nlohmann::json::object();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const std::string& k = cols[i];
    if (c[i].empty())
      o[k] = nullptr;
    else if (k == "mode" || k == "reason")
      o[k] = c[i];
    else if (k == "diverged" || k == "limit_cycle")
      o[k] = c[i] == "1";
    else if (k == "point" || k == "samples")
      o[k] = std::stoll(c[i]);
    else
      o[k] = *parseDouble(c[i]);
  }
  return o;
}

}  // namespace

std::string sweepCsv(const SweepResult& r) {
  std::string out = csvHead(r);
  for (const SweepRow& row : r.rows) out += csvLine(cells(r, row));
  return out;
}

nlohmann::json sweepJson(const SweepResult& r) {
  nlohmann::json j = jsonHead(r);
  const std::vector<std::string> cols = sweepColumns(r);
  nlohmann::json rows = nlohmann::json::array();
  for (const SweepRow& row : r.rows) rows.push_back(jsonRow(r, row, cols));
  j["rows"] = std::move(rows);
  return j;
}

bool isJsonSweepPath(const std::string& path) {
  return path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
}

void writeSweepFile(AtomicFile& out, const SweepResult& r) {
  if (isJsonSweepPath(out.path())) {
    std::string head = jsonHead(r).dump();
    head.pop_back();  // the closing brace: the rows follow, one a line
    out.write(head + ",\"rows\":[\n");
    const std::vector<std::string> cols = sweepColumns(r);
    for (std::size_t i = 0; i < r.rows.size(); ++i)
      out.write(jsonRow(r, r.rows[i], cols).dump() + (i + 1 < r.rows.size() ? ",\n" : "\n"));
    out.write("]}\n");
  } else {
    out.write(csvHead(r));
    for (const SweepRow& row : r.rows) out.write(csvLine(cells(r, row)));
  }
  out.commit();
}

// ---- reading -------------------------------------------------------------------------------

namespace {

struct Reader {
  std::string file;
  [[noreturn]] void fail(std::size_t line, const std::string& what, const std::string& bound,
                         const std::string& got) const {
    throw ParamError(file + (line ? ":" + std::to_string(line) : std::string()) + ": " + what,
                     bound, got);
  }
};

/// Splits one CSV record (RFC 4180 quoting; no newline inside a field: the writer never puts
/// one there). Returns false on a malformed quote.
bool csvSplit(const std::string& line, std::vector<std::string>& out) {
  out.assign(1, std::string());
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          out.back() += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        out.back() += ch;
      }
    } else if (ch == '"') {
      if (!out.back().empty()) return false;
      quoted = true;
    } else if (ch == ',') {
      out.emplace_back();
    } else {
      out.back() += ch;
    }
  }
  return !quoted;
}

/// Fills a row from its cells by column (the inverse of cells()).
SweepRow rowFromCells(const Reader& rd, std::size_t line, const std::vector<std::string>& cols,
                      const std::vector<std::string>& c, std::size_t naxes) {
  SweepRow row;
  Metrics& m = row.result.metrics;
  LimitCycleVerdict& v = row.result.verdict;
  v.applicable = false;
  const auto number = [&](std::size_t i) -> double {
    if (c[i].empty()) return std::numeric_limits<double>::quiet_NaN();
    const auto x = parseDouble(c[i]);
    if (!x) rd.fail(line, cols[i], "a finite number or empty", inQuotes(c[i]));
    return *x;
  };
  const auto integer = [&](std::size_t i) -> long long {
    long long x = -1;
    const auto r = std::from_chars(c[i].data(), c[i].data() + c[i].size(), x);
    if (c[i].empty() || r.ec != std::errc() || r.ptr != c[i].data() + c[i].size() || x < 0)
      rd.fail(line, cols[i], "an integer >= 0", inQuotes(c[i]));
    return x;
  };
  const auto flag = [&](std::size_t i) -> bool {
    if (c[i] != "0" && c[i] != "1") rd.fail(line, cols[i], "0 or 1", inQuotes(c[i]));
    return c[i] == "1";
  };
  const std::pair<const char*, double*> numbers[] = {{"d_max", &m.d_max},
                                                     {"area", &m.area},
                                                     {"d_lat_max", &m.d_lat_max},
                                                     {"dxd_max", &m.dxd_max},
                                                     {"delta_max", &m.delta_max},
                                                     {"u_peak", &m.u_max_abs},
                                                     {"cycle_time", &m.cycle_time},
                                                     {"t_sat", &m.t_sat},
                                                     {"overshoot", &m.overshoot},
                                                     {"t_diverged", &m.t_diverged},
                                                     {"lc_w", &v.w},
                                                     {"lc_uhat_rel", &v.uhat_rel},
                                                     {"lc_margin", &v.margin},
                                                     {"max_overload", &row.result.max_overload}};
  const auto numberField = [&numbers](const std::string& k) -> double* {
    for (const auto& [n, x] : numbers)
      if (k == n) return x;
    return nullptr;
  };
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const std::string& k = cols[i];
    if (k == "point") {
      row.index = static_cast<std::size_t>(integer(i));
    } else if (i >= 1 && i <= naxes) {
      row.values.push_back(number(i));
      if (!std::isfinite(row.values.back())) rd.fail(line, k, "a finite number", "\"\"");
    } else if (k == "mode") {
      const auto mode = enumFromName<AwMode>(c[i]);
      if (!mode) rd.fail(line, k, "one of " + enumNameList<AwMode>(), inQuotes(c[i]));
      row.mode = *mode;
    } else if (double* x = numberField(k)) {
      *x = number(i);
    } else if (k == "samples") {
      row.result.samples = static_cast<long>(integer(i));
    } else if (k == "diverged") {
      m.diverged = flag(i);
    } else if (k == "reason") {
      m.reason = c[i];
    } else if (k == "limit_cycle") {
      v.applicable = !c[i].empty();
      if (v.applicable) v.limit_cycle = flag(i);
    }
  }
  if (m.diverged) {
    // A diverged run carries only its time and reason (as toJson(Metrics) says it).
    m.d_max = m.area = m.d_lat_max = m.dxd_max = m.delta_max = m.u_max_abs = m.t_sat = m.overshoot =
        0;
    m.cycle_time = std::numeric_limits<double>::quiet_NaN();
  }
  return row;
}

std::size_t sizeOf(const Reader& rd, std::size_t line, const std::string& what,
                   const std::string& s) {
  std::size_t x = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    rd.fail(line, what, "an integer >= 0", inQuotes(s));
  return x;
}

void checkHead(const Reader& rd, SweepResult& r) {
  if (r.definition_hash.size() != 64 ||
      r.definition_hash.find_first_not_of("0123456789abcdef") != std::string::npos)
    rd.fail(0, "definition_hash", "64 hexadecimal digits", inQuotes(r.definition_hash));
  if (r.shard_n < 1 || r.shard_n > kMaxShards || r.shard_k < 0 || r.shard_k >= r.shard_n)
    rd.fail(0, "shard", "K/N with 0 <= K < N <= " + std::to_string(kMaxShards),
            std::to_string(r.shard_k) + "/" + std::to_string(r.shard_n));
  if (r.paths.empty() || r.paths.size() > 2)
    rd.fail(0, "paths", "1 or 2 varied paths", std::to_string(r.paths.size()));
  if (r.points > kMaxSweepRuns)
    rd.fail(0, "points", "at most " + std::to_string(kMaxSweepRuns), std::to_string(r.points));
}

void checkRows(const Reader& rd, const SweepResult& r) {
  std::size_t prev = 0;
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const SweepRow& row = r.rows[i];
    if (row.index >= r.points ||
        row.index % static_cast<std::size_t>(r.shard_n) != static_cast<std::size_t>(r.shard_k))
      rd.fail(0, "row " + std::to_string(i + 1) + " point",
              "a point of shard " + std::to_string(r.shard_k) + "/" + std::to_string(r.shard_n) +
                  " below " + std::to_string(r.points),
              std::to_string(row.index));
    if (i && row.index < prev)
      rd.fail(0, "row " + std::to_string(i + 1) + " point", "rows in grid order",
              std::to_string(row.index));
    prev = row.index;
  }
  if (r.rows.size() > kMaxSweepRuns)
    rd.fail(0, "rows", "at most " + std::to_string(kMaxSweepRuns), std::to_string(r.rows.size()));
}

SweepResult readCsv(const Reader& rd, const std::string& text) {
  SweepResult r;
  std::size_t pos = 0, line = 0;
  std::vector<std::string> cols;
  bool formatSeen = false;
  std::vector<std::string> c;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string l = text.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    if (!l.empty() && l.back() == '\r') l.pop_back();
    if (l.empty()) continue;
    if (l[0] == '#') {
      // The head's lines come before the column header: checkHead has judged them there.
      if (!cols.empty())
        rd.fail(line, "head", "\"# \" lines before the column header only", inQuotes(l));
      const std::string body = l.size() > 2 ? l.substr(2) : std::string();
      const auto sp = body.find(' ');
      const std::string key = body.substr(0, sp),
                        val = sp == std::string::npos ? "" : body.substr(sp + 1);
      if (line == 1) {
        if (key != kFormat || val != std::to_string(kVersion))
          rd.fail(line, "format", "\"# fivebar-sweep 1\" (a file of fivebar sweep)", inQuotes(l));
        formatSeen = true;
      } else if (key == "definition_hash") {
        r.definition_hash = val;
      } else if (key == "shard") {
        const auto sl = val.find('/');
        if (sl == std::string::npos) rd.fail(line, "shard", "K/N", inQuotes(val));
        r.shard_k = static_cast<int>(
            std::min<std::size_t>(sizeOf(rd, line, "shard", val.substr(0, sl)), 1u << 30));
        r.shard_n = static_cast<int>(
            std::min<std::size_t>(sizeOf(rd, line, "shard", val.substr(sl + 1)), 1u << 30));
      } else if (key == "points") {
        r.points = sizeOf(rd, line, "points", val);
      } else if (key == "skipped") {
        r.skipped = sizeOf(rd, line, "skipped", val);
      } else if (key == "skipped_why") {
        if (r.skipped_why.size() < kMaxSkippedWhy) r.skipped_why.push_back(val);
      } else if (key == "metric") {
        if (val != "run" && val != "max_overload")
          rd.fail(line, "metric", "run or max_overload", inQuotes(val));
        r.metric = val == "run" ? SweepMetric::Run : SweepMetric::MaxOverload;
      } else if (key == "verdict") {
        r.verdict = val == "1";
      } else if (key == "cancelled") {
        r.cancelled = val == "1";
      }
      continue;
    }
    if (!formatSeen)
      rd.fail(line, "format", "\"# fivebar-sweep 1\" first (a file of fivebar sweep)", inQuotes(l));
    if (!csvSplit(l, c)) rd.fail(line, "CSV", "balanced quotes", inQuotes(l));
    if (cols.empty()) {
      cols = c;
      const auto m = std::find(cols.begin(), cols.end(), "mode");
      if (cols.empty() || cols[0] != "point" || m == cols.end())
        rd.fail(line, "header", "point, the paths, mode, ...", inQuotes(l));
      r.paths.assign(cols.begin() + 1, m);
      checkHead(rd, r);
      if (cols != sweepColumns(r))
        rd.fail(line, "header", "the columns of docs/tuning.md", inQuotes(l));
      continue;
    }
    if (c.size() != cols.size())
      rd.fail(line, "row", std::to_string(cols.size()) + " cells", std::to_string(c.size()));
    if (r.rows.size() >= kMaxSweepRuns)
      rd.fail(line, "rows", "at most " + std::to_string(kMaxSweepRuns), "more");
    r.rows.push_back(rowFromCells(rd, line, cols, c, r.paths.size()));
  }
  if (cols.empty()) rd.fail(0, "header", "a line of column names", "none");
  return r;
}

SweepResult readJson(const Reader& rd, const std::string& text) {
  const nlohmann::json j = parseJsonText(text, rd.file);
  SweepResult r;
  try {
    if (!j.is_object() || j.value("format", "") != kFormat || j.value("version", 0) != kVersion)
      rd.fail(0, "format", "\"fivebar-sweep\" version 1", "another document");
    r.definition_hash = j.at("definition_hash").get<std::string>();
    r.shard_k = j.at("shard").at("k").get<int>();
    r.shard_n = j.at("shard").at("n").get<int>();
    r.points = j.at("points").get<std::size_t>();
    r.skipped = j.at("skipped").get<std::size_t>();
    for (const auto& w : j.at("skipped_why"))
      if (r.skipped_why.size() < kMaxSkippedWhy) r.skipped_why.push_back(w.get<std::string>());
    const std::string metric = j.at("metric").get<std::string>();
    if (metric != "run" && metric != "max_overload")
      rd.fail(0, "metric", "run or max_overload", inQuotes(metric));
    r.metric = metric == "run" ? SweepMetric::Run : SweepMetric::MaxOverload;
    r.verdict = j.at("verdict").get<bool>();
    r.cancelled = j.at("cancelled").get<bool>();
    r.paths = j.at("paths").get<std::vector<std::string>>();
    checkHead(rd, r);
    const std::vector<std::string> cols = sweepColumns(r);
    std::size_t n = 0;
    for (const auto& o : j.at("rows")) {
      ++n;
      std::vector<std::string> c;
      for (const std::string& k : cols) {
        const auto& v = o.at(k);
        if (v.is_null())
          c.emplace_back();
        else if (v.is_boolean())
          c.emplace_back(v.get<bool>() ? "1" : "0");
        else if (v.is_string())
          c.push_back(v.get<std::string>());
        else if (v.is_number_integer() || v.is_number_unsigned())
          c.push_back(std::to_string(v.get<long long>()));
        else if (v.is_number())
          c.push_back(numberText(v.get<double>()));
        else
          rd.fail(0, "rows[" + std::to_string(n - 1) + "]." + k,
                  "a number, a string, true/false or null", shortJson(v));
      }
      if (o.size() != cols.size())
        rd.fail(0, "rows[" + std::to_string(n - 1) + "]", std::to_string(cols.size()) + " keys",
                std::to_string(o.size()));
      if (r.rows.size() >= kMaxSweepRuns)
        rd.fail(0, "rows", "at most " + std::to_string(kMaxSweepRuns), "more");
      r.rows.push_back(rowFromCells(rd, 0, cols, c, r.paths.size()));
    }
  } catch (const nlohmann::json::exception& e) {
    rd.fail(0, "sweep document", "the fields of docs/tuning.md", e.what());
  }
  return r;
}

}  // namespace

SweepResult readSweepFile(const std::string& path) {
  const Reader rd{path};
  const std::string text = readBoundedTextFile(path, "sweep file", kMaxSweepFileBytes);
  const auto first = text.find_first_not_of(" \t\r\n");
  SweepResult r =
      first != std::string::npos && text[first] == '{' ? readJson(rd, text) : readCsv(rd, text);
  checkRows(rd, r);
  return r;
}

// ---- merge ---------------------------------------------------------------------------------

SweepResult mergeSweeps(const std::vector<SweepResult>& shards) {
  if (shards.empty()) throw ParamError("merge", "at least one shard", "none");
  const SweepResult& a = shards.front();
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const SweepResult& s = shards[i];
    if (s.shard_n < 1 || s.shard_n > kMaxShards || s.shard_k < 0 || s.shard_k >= s.shard_n)
      throw ParamError("file " + std::to_string(i + 1) + " shard",
                       "K/N with 0 <= K < N <= " + std::to_string(kMaxShards),
                       std::to_string(s.shard_k) + "/" + std::to_string(s.shard_n));
  }
  std::vector<int> seen(static_cast<std::size_t>(a.shard_n), -1);
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const SweepResult& s = shards[i];
    const std::string which = "file " + std::to_string(i + 1);
    if (s.definition_hash != a.definition_hash)
      throw ParamError(
          which,
          "a shard of the same sweep (definition hash " + a.definition_hash.substr(0, 16) + "...)",
          s.definition_hash.substr(0, 16) + "...",
          "a shard of another sweep: other axes, modes, plant, metric or parameter set");
    if (s.shard_n != a.shard_n || s.points != a.points || s.paths != a.paths)
      throw ParamError(which, "shard of " + std::to_string(a.shard_n) + " parts",
                       std::to_string(s.shard_k) + "/" + std::to_string(s.shard_n));
    if (s.cancelled)
      throw ParamError(which, "a complete shard",
                       "a cancelled one (shard " + std::to_string(s.shard_k) + ")");
    int& prev = seen[static_cast<std::size_t>(s.shard_k)];
    if (prev >= 0)
      throw ParamError(which, "each shard once",
                       "shard " + std::to_string(s.shard_k) + "/" + std::to_string(s.shard_n) +
                           " again (also file " + std::to_string(prev + 1) + ")");
    prev = static_cast<int>(i);
  }
  std::string missing;
  for (std::size_t k = 0; k < seen.size(); ++k)
    if (seen[k] < 0) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  if (!missing.empty())
    throw ParamError("merge", "all " + std::to_string(a.shard_n) + " shards",
                     "shard(s) " + missing + " missing");

  SweepResult m;
  m.paths = a.paths;
  m.points = a.points;
  m.definition_hash = a.definition_hash;
  m.verdict = a.verdict;
  m.metric = a.metric;
  // Rows in grid order: the shards interleave (point % N == K).
  std::vector<const SweepRow*> all;
  std::vector<std::pair<std::size_t, std::string>> why;
  for (const SweepResult& s : shards) {
    for (const SweepRow& r : s.rows) all.push_back(&r);
    m.skipped += s.skipped;
    for (const std::string& w : s.skipped_why) {
      std::size_t pt = 0;
      std::sscanf(w.c_str(), "point %zu", &pt);
      why.emplace_back(pt, w);
    }
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const SweepRow* x, const SweepRow* y) { return x->index < y->index; });
  m.rows.reserve(all.size());
  for (const SweepRow* r : all) m.rows.push_back(*r);
  std::stable_sort(why.begin(), why.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  for (std::size_t i = 0; i < why.size() && i < kMaxSkippedWhy; ++i)
    m.skipped_why.push_back(why[i].second);
  return m;
}

}  // namespace fivebar::tune
