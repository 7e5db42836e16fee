// Bounded work (issue #13, the Hang and Memory classes of the trajectory and the run): a
// scenario of 100 000 segments is checked and run by `fivebar run` well within a minute (it
// used to be quadratic and never finished); a long run's peak memory does not grow with its
// length, with or without --trace (the trace is streamed, the metrics accumulate); a run beyond
// the sample-count limit is refused at once with exit 2, naming controller.Ts and
// simulation.t_end. The full hour at 4 kHz (14.4 M samples) is the benchmark's
// (bench/bounded, docs/benchmarks.md): here two shorter runs, 8x apart in length, bound the
// growth of memory per sample.

#include <gtest/gtest.h>

#include <string>

#include "tests/robustness/long_runs.hpp"
#include "tests/robustness/robustness_support.hpp"

namespace {

using fivebar::robustness::longRunParams;
using fivebar::robustness::manySegmentScenario;
using fivebar::robustness::RunLimits;
using fivebar::robustness::Scratch;

/// Lines of a file (the rows of a trace CSV plus its header), counted without reading it whole.
long lineCount(const fivebar::robustness::fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  long n = 0;
  char buf[1 << 16];
  while (f.read(buf, sizeof buf) || f.gcount() > 0) {
    for (std::streamsize i = 0; i < f.gcount(); ++i) n += buf[i] == '\n';
    if (!f) break;
  }
  return n;
}

TEST(BoundedWork, AHundredThousandSegmentScenarioRunsWithinTheTimeout) {
  // About 10 s of CPU (docs/benchmarks.md); the quadratic search of before needed hours. The
  // bound is generous for a machine shared by several builds (2 cores, load 15: 121 s wall
  // for 10 s of CPU was seen), within CTest's 120 s.
  Scratch s;
  s.write("many.json", manySegmentScenario(100000));
  RunLimits l;
  l.timeoutSeconds = 110;
  const auto r = s.run(Scratch::cli("run --scenario many.json"), l);
  ASSERT_EQ(r.code, 0) << r.describe() << "\n" << r.err;
  // 2 ms per segment at 4 kHz: 800 000 samples and the one at t_end.
  EXPECT_NE(r.out.find("800001 samples"), std::string::npos) << r.out;
  RecordProperty("seconds", std::to_string(r.seconds));
}

TEST(BoundedWork, ALongRunsMemoryDoesNotGrowWithItsLength) {
  Scratch s;
  // 15 s and 120 s at 4 kHz: 60 000 and 480 000 samples. Kept whole, the difference alone
  // would be 420 000 rows of 232 bytes, 93 MiB (and more as CSV text).
  s.write("short.json", longRunParams(15));
  s.write("long.json", longRunParams(120));
  RunLimits l;
  l.timeoutSeconds = 100;
  l.memoryLimitMiB = 1024;
  for (const bool trace : {false, true}) {
    const std::string opt = trace ? " --trace t.csv" : "";
    const auto a = s.run(Scratch::cli("run --params short.json" + opt), l);
    ASSERT_EQ(a.code, 0) << a.describe() << "\n" << a.err;
    if (trace) EXPECT_EQ(lineCount(s / "t.csv"), 60001 + 1);
    const auto b = s.run(Scratch::cli("run --params long.json" + opt), l);
    ASSERT_EQ(b.code, 0) << b.describe() << "\n" << b.err;
    EXPECT_NE(b.out.find("480001 samples"), std::string::npos) << b.out;
    if (trace) EXPECT_EQ(lineCount(s / "t.csv"), 480001 + 1);
    const long growthKiB = b.peakRssKiB - a.peakRssKiB;
    EXPECT_LT(growthKiB, 8 * 1024) << (trace ? "with" : "without") << " --trace: " << a.peakRssKiB
                                   << " KiB for 15 s, " << b.peakRssKiB << " KiB for 120 s";
    EXPECT_LT(b.peakRssKiB, 200 * 1024);
    RecordProperty(trace ? "peak_kib_trace" : "peak_kib", std::to_string(b.peakRssKiB));
  }
}

TEST(BoundedWork, ARunBeyondTheSampleLimitIsRefusedAtOnce) {
  Scratch s;
  s.write("huge.json", longRunParams(3600, 1e-6));  // 3.6e9 samples
  RunLimits l;
  l.timeoutSeconds = 20;
  l.memoryLimitMiB = 1024;
  const auto r = s.run(Scratch::cli("run --params huge.json --trace t.csv"), l);
  EXPECT_EQ(r.code, 2) << r.describe() << "\n" << r.err;
  EXPECT_NE(r.err.find("controller.Ts"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("simulation.t_end"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2e+07"), std::string::npos) << "the limit: " << r.err;
  EXPECT_NE(r.err.find("3.6e+09"), std::string::npos) << "the run's count: " << r.err;
  EXPECT_LT(r.seconds, 10.0);
  // Nothing was written: no trace, no temporary.
  const auto names = s.list();
  for (const auto& n : names) EXPECT_EQ(n.find("t.csv"), std::string::npos) << n;
  // compare refuses it the same way.
  const auto c = s.run(Scratch::cli("compare --params huge.json"), l);
  EXPECT_EQ(c.code, 2) << c.describe() << "\n" << c.err;
  EXPECT_NE(c.err.find("controller.Ts"), std::string::npos) << c.err;
}

}  // namespace
