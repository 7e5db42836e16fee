// fivebar-bench-jitter: the controller loop's period jitter while it streams telemetry at full
// rate (issue: median, p99, p99.9 over 10 s at 4 kHz). Starts fivebar-controller with
// --report-jitter, connects as a client, subscribes to every cycle and keeps the robot running
// the scenario (START again after each run), checks that the row sequence has no gap, and
// prints the controller's statistics.
//
//   fivebar-bench-jitter [--seconds S] [--runs N] [-- controller options...]
//   e.g. fivebar-bench-jitter --runs 3 -- --plant bullet

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tests/app/controller_process.hpp"
#include "tests/app/link_client.hpp"

namespace {

using namespace fivebar;

struct RunResult {
  std::string jitter;
  std::uint64_t rows = 0, gaps = 0, runs = 0;
};

RunResult measure(double seconds, const std::vector<std::string>& extra) {
  std::vector<std::string> args{"--report-jitter", std::to_string(seconds)};
  args.insert(args.end(), extra.begin(), extra.end());
  testing::ControllerProcess proc(FIVEBAR_CONTROLLER, args);
  testing::LinkClient c;
  c.connect(proc.port());
  const auto hs = c.handshake("fivebar-bench-jitter");
  if (!std::holds_alternative<link::Welcome>(hs)) throw std::runtime_error("handshake refused");
  c.takeControl();  // protocol 1.1: only the controlling session may ARM and START
  RunResult r;
  c.send(link::Arm{});
  c.send(link::Start{});
  c.send(link::Subscribe{1, 0});
  std::uint64_t expected = 0;
  bool subscribed = false;
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds + 0.5);
  while (std::chrono::steady_clock::now() < until) {
    auto m = c.nextMessage(200);
    if (!m) {
      if (c.closed()) throw std::runtime_error("the controller closed the link");
      continue;
    }
    if (std::get_if<link::Subscribed>(&*m)) subscribed = true;
    if (const auto* s = std::get_if<link::State>(&*m)) {
      if (s->reason == link::StateReason::kRunComplete) {
        ++r.runs;
        c.send(link::Start{});  // keep the loop busy with motion, not with holding
      }
    }
    if (const auto* t = std::get_if<link::Telemetry>(&*m)) {
      if (subscribed && t->firstRowSeq != expected) ++r.gaps;
      expected = t->firstRowSeq + t->rowCount;
      r.rows += t->rowCount;
    }
  }
  r.jitter = proc.readLine(static_cast<int>(seconds * 1000) + 5000);
  c.send(link::Disarm{});
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10;
  int runs = 1;
  std::vector<std::string> extra;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (a == "--runs" && i + 1 < argc) {
      runs = std::atoi(argv[++i]);
    } else if (a == "--") {
      for (++i; i < argc; ++i) extra.emplace_back(argv[i]);
    } else {
      std::fprintf(
          stderr, "usage: fivebar-bench-jitter [--seconds S] [--runs N] [-- controller options]\n");
      return 2;
    }
  }
  if (!(seconds > 0 && seconds <= 60) || runs < 1) {
    std::fprintf(stderr, "fivebar-bench-jitter: expected --seconds in (0, 60] and --runs >= 1\n");
    return 2;
  }
  try {
    for (int k = 0; k < runs; ++k) {
      const RunResult r = measure(seconds, extra);
      std::printf(
          "run %d: %s\n       telemetry: %llu rows received, %llu gaps; %llu scenario runs "
          "completed\n",
          k + 1, r.jitter.c_str(), static_cast<unsigned long long>(r.rows),
          static_cast<unsigned long long>(r.gaps), static_cast<unsigned long long>(r.runs));
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fivebar-bench-jitter: %s\n", e.what());
    return 1;
  }
  return 0;
}
