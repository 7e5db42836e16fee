// fivebar sweep | sweep merge (issue #18): a 1-D or 2-D grid over schema fields, every point run
// as `fivebar run --metrics` runs it, on all cores; shards of a grid and their merge.
// docs/tuning.md.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "app/cli/command.hpp"
#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"
#include "core/tune/sweep.hpp"

namespace fivebar::cli {
namespace {

struct SweepOpts {
  std::string params, modes, plant, scenario, out, metric = "run", shard;
  std::vector<std::string> vary;
  bool quiet = false;
  int threads = 0;
};
struct MergeOpts {
  std::string out;
  std::vector<std::string> files;
};

/// "K/N" with 0 <= K < N (N >= 1).
void parseShard(const std::string& s, int& k, int& n) {
  const auto sl = s.find('/');
  const ParamError bad("--shard",
                       "K/N with 0 <= K < N (N <= " + std::to_string(tune::kMaxShards) + ")",
                       "\"" + shortText(s) + "\"");
  if (sl == std::string::npos) throw bad;
  try {
    std::size_t a = 0, b = 0;
    k = std::stoi(s.substr(0, sl), &a);
    n = std::stoi(s.substr(sl + 1), &b);
    if (a != sl || b != s.size() - sl - 1) throw bad;
  } catch (const std::logic_error&) {
    throw bad;
  }
  if (n < 1 || n > tune::kMaxShards || k < 0 || k >= n) throw bad;
}

/// A progress bar on stderr, redrawn in place: only when stderr is a terminal (a log file or
/// a batch system's output gets the summary on stdout, not a thousand redraws).
class ProgressBar {
 public:
  explicit ProgressBar(bool on) : on_(on && ::isatty(2)) {}
  void operator()(std::size_t done, std::size_t total) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    constexpr int kWidth = 40;
    const int fill = total ? static_cast<int>(kWidth * done / total) : kWidth;
    std::fprintf(stderr, "\rsweep [%s%s] %zu/%zu runs", std::string(fill, '#').c_str(),
                 std::string(kWidth - fill, ' ').c_str(), done, total);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point last_{};
};

/// The summary goes to stdout, or to stderr when the sweep itself is written to stdout
/// (--out -).
void printSummary(const tune::SweepResult& r, const std::string& out) {
  std::ostream& os = isStdoutName(out) ? std::cerr : std::cout;
  os << "sweep " << r.definition_hash.substr(0, 16) << ": " << r.points << " points";
  if (r.shard_n > 1) os << " (shard " << r.shard_k << "/" << r.shard_n << ")";
  std::size_t diverged = 0;
  for (const tune::SweepRow& row : r.rows) diverged += row.result.metrics.diverged ? 1 : 0;
  os << ", " << r.rows.size() << " rows, " << diverged << " diverged, " << r.skipped
     << " points left out (refused: a cross-field bound such as T2 < T1, the workspace, the run "
        "length)\n";
  for (const std::string& w : r.skipped_why) os << "  left out: " << w << "\n";
  os << "wrote " << out << "\n";
}

int doSweep(const SweepOpts& o) {
  if (o.out.empty()) throw ParamError("--out", "FILE.csv or FILE.json", "nothing");
  if (o.vary.empty()) throw ParamError("--vary", "PATH=LO:HI:N[:log], once or twice", "nothing");
  ParamSet p = loadParams(o.params);
  applyScenario(p, o.scenario);
  tune::SweepSpec s;
  for (const std::string& v : o.vary) s.axes.push_back(tune::parseSweepAxis(v, "--vary"));
  if (!o.modes.empty()) s.modes = modeList(o.modes, "--mode");
  s.plant = plantOption(o.plant);
  if (o.metric == "max_overload")
    s.metric = tune::SweepMetric::MaxOverload;
  else if (o.metric != "run")
    throw ParamError("--metric", "run or max_overload", "\"" + shortText(o.metric) + "\"");
  if (!o.shard.empty()) parseShard(o.shard, s.shard_k, s.shard_n);
  if (o.threads < 0 || o.threads > 1024)
    throw ParamError("--threads", "in [0, 1024] (0: all cores)", std::to_string(o.threads));
  // The output is checked (and its temporary created) before the sweep: a refused target costs
  // no run.
  AtomicFile out(o.out, inputsOf(o.params, p));
  s.base = withScenarioInlined(p);
  ProgressBar bar(!o.quiet);
  tune::SweepCallbacks cb;
  cb.progress = [&bar](std::size_t done, std::size_t total) { bar(done, total); };
  const tune::SweepResult r = tune::runSweep(s, cb, o.threads);
  tune::writeSweepFile(out, r);
  printSummary(r, o.out);
  return kExitOk;
}

int doMerge(const MergeOpts& o) {
  std::vector<tune::SweepResult> shards;
  for (const std::string& f : o.files) shards.push_back(tune::readSweepFile(f));
  AtomicFile out(o.out, o.files);
  tune::SweepResult m;
  try {
    m = tune::mergeSweeps(shards);
  } catch (const ParamError& e) {
    // Name the file, not its place in the list.
    const std::string& f = e.field();
    if (f.rfind("file ", 0) == 0) {
      const std::size_t i = std::stoul(f.substr(5)) - 1;
      if (i < o.files.size()) throw ParamError(o.files[i], e.bound(), e.value(), e.detail());
    }
    throw;
  }
  tune::writeSweepFile(out, m);
  printSummary(m, o.out);
  return kExitOk;
}

const Registrar reg([](CLI::App& app, std::vector<std::pair<CLI::App*, Action*>>& actions) {
  static SweepOpts so;
  static MergeOpts mo;
  static Action sweep = [] { return doSweep(so); };
  static Action merge = [] { return doMerge(mo); };
  CLI::App* s = app.add_subcommand(
      "sweep",
      "run a 1-D or 2-D grid over parameter fields, every point as `fivebar run` runs "
      "it (docs/tuning.md)");
  s->add_option("--params", so.params, "parameter set (JSON); defaults if omitted");
  s->add_option("--mode", so.modes,
                "mode or comma-separated modes (linear|saturated|awcs|awca|clamping|backcalc|"
                "vector; default: the set's)");
  s->add_option("--vary", so.vary,
                "PATH=LO:HI:N[:log]: N values of a numeric schema field from LO to HI "
                "(geometric with :log); once (1-D) or twice (2-D)")
      ->take_all();
  s->add_option("--plant", so.plant, "ideal|model|bullet (default: the set's)");
  s->add_option("--scenario", so.scenario, "paper|mild|severe|diagonal or a scenario JSON file");
  s->add_option("--out", so.out, "FILE.csv or FILE.json (written atomically)");
  s->add_option("--metric", so.metric,
                "run (the metrics of fivebar run, default) or max_overload (also the largest "
                "scenario.speed_factor in [0.25, 4] that does not diverge, by bisection)");
  s->add_flag("--quiet", so.quiet, "no progress bar (drawn on stderr when it is a terminal)");
  s->add_option("--shard", so.shard,
                "K/N: run only the grid points with index % N == K (then fivebar sweep merge)");
  s->add_option("--threads", so.threads, "worker threads (default 0: all cores)");
  CLI::App* m = s->add_subcommand(
      "merge", "join the shards of one sweep (each file once, all of them) into OUT");
  m->add_option("OUT", mo.out, "the merged sweep, .csv or .json")->required();
  m->add_option("FILES", mo.files, "the shards (CSV or JSON files of fivebar sweep --shard)")
      ->required();
  // merge first: when it is parsed, sweep is parsed too.
  actions.emplace_back(m, &merge);
  actions.emplace_back(s, &sweep);
});

}  // namespace
}  // namespace fivebar::cli
