// The suite's own harness: a crash, a hang and a memory blow-up of a child are seen as such,
// so that the tests built on it cannot pass by not noticing.
#include <gtest/gtest.h>

#include "tests/robustness/robustness_support.hpp"

namespace {

using fivebar::robustness::RunLimits;
using fivebar::robustness::Scratch;

TEST(RobustnessHarness, SeesExitCodesSignalsAndOutput) {
  Scratch s;
  auto r = s.run("echo out; echo err >&2; exit 3");
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  r = s.run("kill -SEGV $$");
  EXPECT_EQ(r.code, -1);
  EXPECT_EQ(r.signal, SIGSEGV) << r.describe();
}

TEST(RobustnessHarness, KillsAHangAtTheTimeout) {
  Scratch s;
  RunLimits l;
  l.timeoutSeconds = 0.5;
  const auto r = s.run("sleep 30", l);
  EXPECT_TRUE(r.timedOut);
  EXPECT_LT(r.seconds, 5.0);
}

TEST(RobustnessHarness, MeasuresPeakMemoryAndLimitsIt) {
  Scratch s;
  // dd reading 64 MiB into one buffer: the peak RSS must show it.
  auto r = s.run("dd if=/dev/zero of=/dev/null bs=64M count=1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GE(r.peakRssKiB, 60 * 1024);
  RunLimits l;
  l.memoryLimitMiB = 32;
  r = s.run("dd if=/dev/zero of=/dev/null bs=64M count=1", l);
  EXPECT_NE(r.code, 0) << "a 64 MiB buffer under a 32 MiB limit";
}

TEST(RobustnessHarness, BoundsTheOutputItKeeps) {
  Scratch s;
  RunLimits l;
  l.outputLimit = 1000;
  const auto r = s.run("head -c 100000 /dev/zero", l);
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.outBytes, 100000u);
  EXPECT_EQ(r.out.size(), 1000u);
}

}  // namespace
