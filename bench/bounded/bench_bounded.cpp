// fivebar-bench-bounded: bounded work of `fivebar run` (issue #13, "Performance"), measured on
// child processes so that a program built from another commit can be compared (--fivebar).
//   memory:   a one-hour run at 4 kHz (14.4 M samples) with metrics only, and with --trace
//             (the file is removed afterwards): peak RSS (ru_maxrss), wall and CPU time. Goal:
//             <= 200 MB each.
//   segments: scenarios of 1e3, 1e4, 1e5 segments (2 ms each, tests/robustness/long_runs.hpp):
//             reading, check and run, as wall and CPU time per segment. Goal: linear (the same
//             time per segment at every size).
// Medians over --reps runs. A run past --timeout is killed and reported as such (the quadratic
// code of before does not finish 1e5 segments).
//
//   fivebar-bench-bounded [memory|segments|all] [--fivebar PATH] [--reps N] [--timeout S]
//                         [--hour S] [--memory-limit-mib M] [--dir DIR]

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/robustness/long_runs.hpp"

namespace {

namespace fs = std::filesystem;

struct Child {
  int code = -1;
  bool timedOut = false;
  double wall = 0, cpu = 0;
  long maxRssKiB = 0;
};

/// Runs argv with stdout and stderr to /dev/null, under an address-space limit (0: none).
Child runChild(const std::vector<std::string>& argv, double timeout, long limitMiB) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::fflush(nullptr);  // else the child's freopen writes our buffered lines again
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (!std::freopen("/dev/null", "w", stdout) || !std::freopen("/dev/null", "w", stderr))
      ::_exit(126);
    if (limitMiB > 0) {
      const rlim_t b = static_cast<rlim_t>(limitMiB) << 20;
      const rlimit rl{b, b};
      ::setrlimit(RLIMIT_AS, &rl);
    }
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  Child c;
  int status = 0;
  rusage ru{};
  const auto deadline = start + std::chrono::duration<double>(timeout);
  for (;;) {
    if (::wait4(pid, &status, WNOHANG, &ru) == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      c.timedOut = true;
      ::kill(pid, SIGKILL);
      ::wait4(pid, &status, 0, &ru);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  c.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  c.cpu = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
          1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  c.maxRssKiB = ru.ru_maxrss;
  if (!c.timedOut && WIFEXITED(status)) c.code = WEXITSTATUS(status);
  return c;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

struct Options {
  std::string what = "all", fivebar = FIVEBAR_CLI, dir;
  int reps = 3;
  double timeout = 1800, hour = 3600;
  long memoryLimitMiB = 0;
};

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

void memory(const Options& o, const fs::path& dir) {
  const fs::path params = dir / "hour.json", trace = dir / "hour.csv";
  write(params, fivebar::robustness::longRunParams(o.hour));
  std::printf("memory: fivebar run, t_end = %g s at 4 kHz (%.0f samples), %d runs each\n", o.hour,
              o.hour / 0.00025, o.reps);
  std::printf(
      "| run | peak RSS (median, MiB) | wall (s) | CPU (s) | exits |\n| --- | ---: | ---: "
      "| ---: | --- |\n");
  for (const bool withTrace : {false, true}) {
    std::vector<double> rss, wall, cpu;
    std::string exits;
    std::uintmax_t bytes = 0;
    for (int i = 0; i < o.reps; ++i) {
      std::vector<std::string> argv{o.fivebar, "run", "--params", params.string()};
      if (withTrace) argv.insert(argv.end(), {"--trace", trace.string()});
      const Child c = runChild(argv, o.timeout, o.memoryLimitMiB);
      rss.push_back(static_cast<double>(c.maxRssKiB) / 1024.0);
      wall.push_back(c.wall);
      cpu.push_back(c.cpu);
      exits += (exits.empty() ? "" : ",") +
               (c.timedOut ? std::string("timeout") : std::to_string(c.code));
      std::error_code ec;
      if (withTrace) bytes = std::max(bytes, fs::file_size(trace, ec) * !ec);
      fs::remove(trace, ec);
      for (const auto& e : fs::directory_iterator(dir))  // a killed run's temporary
        if (e.path().filename().string().rfind("hour.csv.tmp", 0) == 0) fs::remove(e.path(), ec);
    }
    std::printf("| %s | %.1f | %.1f | %.1f | %s |\n", withTrace ? "with --trace" : "metrics only",
                median(rss), median(wall), median(cpu), exits.c_str());
    if (withTrace) std::printf("(trace file: %.2f GB)\n", static_cast<double>(bytes) / 1e9);
    std::fflush(stdout);
  }
}

void segments(const Options& o, const fs::path& dir) {
  std::printf("segments: fivebar run --scenario FILE (read, check, run), %d runs each\n", o.reps);
  std::printf(
      "| segments | wall (median, s) | CPU (median, s) | CPU per segment (us) | wall per "
      "segment (us) | peak RSS (MiB) | exits |\n| ---: | ---: | ---: | ---: | ---: | "
      "---: | --- |\n");
  for (const long n : {1000L, 10000L, 100000L}) {
    const fs::path file = dir / ("segments-" + std::to_string(n) + ".json");
    write(file, fivebar::robustness::manySegmentScenario(n));
    std::vector<double> wall, cpu, rss;
    std::string exits;
    bool gaveUp = false;
    for (int i = 0; i < o.reps && !gaveUp; ++i) {
      const Child c =
          runChild({o.fivebar, "run", "--scenario", file.string()}, o.timeout, o.memoryLimitMiB);
      wall.push_back(c.wall);
      cpu.push_back(c.cpu);
      rss.push_back(static_cast<double>(c.maxRssKiB) / 1024.0);
      exits += (exits.empty() ? "" : ",") +
               (c.timedOut ? std::string("timeout") : std::to_string(c.code));
      gaveUp = c.timedOut;  // once is enough to know
    }
    const double w = median(wall), u = median(cpu);
    std::printf("| %ld | %.2f | %.2f | %.1f | %.1f | %.1f | %s |\n", n, w, u, 1e6 * u / n,
                1e6 * w / n, median(rss), exits.c_str());
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "memory" || a == "segments" || a == "all")
      o.what = a;
    else if (a == "--fivebar")
      o.fivebar = next();
    else if (a == "--reps")
      o.reps = std::max(1, std::atoi(next().c_str()));
    else if (a == "--timeout")
      o.timeout = std::atof(next().c_str());
    else if (a == "--hour")
      o.hour = std::atof(next().c_str());
    else if (a == "--memory-limit-mib")
      o.memoryLimitMiB = std::atol(next().c_str());
    else if (a == "--dir")
      o.dir = next();
    else {
      std::fprintf(stderr,
                   "usage: fivebar-bench-bounded [memory|segments|all] [--fivebar PATH] [--reps "
                   "N] [--timeout S] [--hour S] [--memory-limit-mib M] [--dir DIR]\n");
      return 2;
    }
  }
  fs::path dir = o.dir.empty() ? fs::temp_directory_path() : fs::path(o.dir);
  dir /= "fivebar-bench-bounded-" + std::to_string(::getpid());
  fs::create_directories(dir);
  std::printf("fivebar: %s\n", o.fivebar.c_str());
  try {
    if (o.what != "memory") segments(o, dir);
    if (o.what != "segments") memory(o, dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fivebar-bench-bounded: %s\n", e.what());
    fs::remove_all(dir);
    return 1;
  }
  fs::remove_all(dir);
  return 0;
}
