// core/tune/sweep.hpp: the axes, the grid, cancel, the overload bisection, the files and the
// merge (docs/tuning.md). The command line side is in sweep_cli_test.cpp.

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/params/schema.hpp"
#include "core/sim/simulator.hpp"
#include "core/tune/sweep.hpp"

namespace {

using namespace fivebar;
using namespace fivebar::tune;
namespace fs = std::filesystem;

/// The ParamError of f, or fails.
template <class F>
ParamError errorOf(F f) {
  try {
    f();
  } catch (const ParamError& e) {
    return e;
  }
  ADD_FAILURE() << "no ParamError";
  return ParamError("", "", "");
}

TEST(SweepAxis, ParsesAndSpaces) {
  const SweepAxis a = parseSweepAxis("anti_windup.T2=0.001:0.005:5");
  EXPECT_EQ(a.path, "anti_windup.T2");
  const std::vector<double> v = a.values();
  ASSERT_EQ(v.size(), 5u);
  EXPECT_EQ(v.front(), 0.001);
  EXPECT_EQ(v.back(), 0.005);  // the ends exactly
  for (std::size_t i = 1; i < v.size(); ++i) EXPECT_NEAR(v[i] - v[i - 1], 0.001, 1e-15);
  const SweepAxis g = parseSweepAxis("controller.D=0.1:10:3:log");
  EXPECT_TRUE(g.log);
  const std::vector<double> w = g.values();
  EXPECT_EQ(w.front(), 0.1);
  EXPECT_NEAR(w[1], 1.0, 1e-12);  // geometric
  EXPECT_EQ(w.back(), 10.0);
  EXPECT_EQ(parseSweepAxis("saturation.u_max[1]=10:20:1").values(), std::vector<double>{10});
}

TEST(SweepAxis, RefusesNamingTheBound) {
  EXPECT_NE(std::string(errorOf([] { parseSweepAxis("foo.bar=1:2:3"); }).what()).find("foo.bar"),
            std::string::npos);
  EXPECT_EQ(errorOf([] { parseSweepAxis("anti_windup.mode=1:2:3"); }).bound(),
            "a numeric field (a number or a pair element)");
  // A pair needs its index.
  EXPECT_EQ(errorOf([] { parseSweepAxis("saturation.u_max=1:2:3"); }).field(), "--vary");
  EXPECT_EQ(errorOf([] { parseSweepAxis("anti_windup.T2=0.001:0.002:0"); }).bound(),
            "an integer in [1, 1000]");
  EXPECT_EQ(errorOf([] { parseSweepAxis("anti_windup.T2=0.001:0.002:1001"); }).bound(),
            "an integer in [1, 1000]");
  EXPECT_EQ(errorOf([] { parseSweepAxis("anti_windup.T2=0.002:0.001:3"); }).field(),
            "--vary anti_windup.T2 HI");
  // The field's own bounds (T2 > 0).
  const ParamError lo = errorOf([] { parseSweepAxis("anti_windup.T2=0:0.001:3"); });
  EXPECT_EQ(lo.field(), "--vary anti_windup.T2 LO");
  EXPECT_EQ(lo.bound(), findFieldSpec("anti_windup.T2")->boundText());
  EXPECT_EQ(errorOf([] { parseSweepAxis("controller.D=x:1:3"); }).bound(), "a finite number");
  EXPECT_EQ(errorOf([] { parseSweepAxis("anti_windup.T2=0.001:0.002"); }).bound(),
            "PATH=LO:HI:N[:log]");
  EXPECT_EQ(errorOf([] { parseSweepAxis("anti_windup.T2=0.001:0.002:3:lin"); }).bound(),
            "PATH=LO:HI:N[:log]");
  const FieldSpec* f = findFieldSpec("plant.mismatch.payload");
  ASSERT_TRUE(f && f->inBounds(0));
  EXPECT_EQ(errorOf([] { parseSweepAxis("plant.mismatch.payload=0:1:3:log"); }).bound(),
            "> 0 with :log");
}

/// The paper scenario, T1 = 100 ms (so that T2 may go to 60 ms), one mode.
SweepSpec paperSpec(const std::string& vary, std::size_t modes = 1) {
  SweepSpec s;
  s.base.anti_windup.T1 = 0.1;
  s.axes = {parseSweepAxis(vary)};
  s.modes = {AwMode::Awca, AwMode::Awcs};
  s.modes.resize(modes);
  s.plant = PlantType::Model;
  return s;
}

TEST(Sweep, CrossFieldViolationsLeftOutAndCounted) {
  SweepSpec s = paperSpec("anti_windup.T2=0.05:0.15:3");
  s.axes.push_back(parseSweepAxis("controller.D=0.6:0.8:2"));
  const SweepResult r = runSweep(s, {}, 2);
  EXPECT_EQ(r.points, 6u);
  EXPECT_EQ(r.skipped, 4u);  // T2 = 0.1 (not < T1) and 0.15, each with two D
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].values, (std::vector<double>{0.05, 0.6}));
  EXPECT_EQ(r.rows[1].values, (std::vector<double>{0.05, 0.8}));
  ASSERT_EQ(r.skipped_why.size(), 4u);
  EXPECT_NE(r.skipped_why[0].find("point 2: anti_windup.T2"), std::string::npos)
      << r.skipped_why[0];
  EXPECT_THROW(pointParams(s, {0.1, 0.6}), ParamError);
}

TEST(Sweep, RowsEqualSimulateAndTheGridOrderWhateverTheThreads) {
  SweepSpec s = paperSpec("anti_windup.T2=0.005:0.03:3", 2);
  s.verdict = false;
  const SweepResult one = runSweep(s, {}, 1), two = runSweep(s, {}, 2);
  ASSERT_EQ(one.rows.size(), 6u);
  EXPECT_EQ(sweepCsv(one), sweepCsv(two));
  for (const SweepRow& row : one.rows) {
    const RunResult rr = simulate(pointParams(s, row.values), row.mode, PlantType::Model, true,
                                  RunOptions{.keep_trace = false});
    nlohmann::json a = toJson(row.result.metrics), b = toJson(rr.metrics);
    a.erase("parts");  // the rows keep no per-part metrics (not a column)
    b.erase("parts");
    EXPECT_EQ(a, b);
    EXPECT_EQ(row.result.metrics.d_max, rr.metrics.d_max);
    EXPECT_EQ(row.result.metrics.area, rr.metrics.area);
    EXPECT_EQ(row.result.metrics.cycle_time, rr.metrics.cycle_time);
    EXPECT_EQ(row.result.samples, rr.samples);
  }
}

TEST(Sweep, CancelStopsSoonAndKeepsThePointsDone) {
  SweepSpec s = paperSpec("anti_windup.T2=0.002:0.06:200");
  std::atomic<std::size_t> seen{0};
  std::atomic<bool> cancel{false};
  std::chrono::steady_clock::time_point asked;
  SweepCallbacks cb;
  cb.progress = [&](std::size_t done, std::size_t) {
    seen = done;
    if (done >= 4 && !cancel) {
      asked = std::chrono::steady_clock::now();
      cancel = true;
    }
  };
  cb.cancel = [&] { return cancel.load(); };
  const SweepResult r = runSweep(s, cb, 2);
  const auto took = std::chrono::steady_clock::now() - asked;
  EXPECT_TRUE(r.cancelled);
  EXPECT_LT(took, std::chrono::milliseconds(100));
  EXPECT_GE(r.rows.size(), 4u);
  EXPECT_LT(r.rows.size(), 50u);
  // The points kept are whole runs: equal to a run of their set.
  for (const SweepRow& row : r.rows) {
    EvalOptions eo;
    eo.mode = AwMode::Awca;
    eo.plant = PlantType::Model;
    const PointResult p = evaluateSet(pointParams(s, row.values), eo);
    EXPECT_EQ(p.samples, row.result.samples);
    EXPECT_EQ(p.metrics.cycle_time, row.result.metrics.cycle_time);
  }
}

bool divergesAt(ParamSet p, double factor) {
  p.scenario.speed_factor = factor;
  return simulate(p, AwMode::Awca, PlantType::Model, true, RunOptions{.keep_trace = false})
      .metrics.diverged;
}

TEST(Sweep, MaxOverloadAgainstAnIndependentBisection) {
  SweepSpec s = paperSpec("anti_windup.T2=0.005:0.03:2");
  s.metric = SweepMetric::MaxOverload;
  const SweepResult r = runSweep(s, {}, 2);
  ASSERT_EQ(r.rows.size(), 2u);
  for (const SweepRow& row : r.rows) {
    const double f = row.result.max_overload;
    ASSERT_TRUE(f > s.overload.lo && f < s.overload.hi) << f;
    const ParamSet p = pointParams(s, row.values);
    // What it says: f survives, a factor rel_tol above diverges.
    EXPECT_FALSE(divergesAt(p, f));
    EXPECT_TRUE(divergesAt(p, f * (1 + s.overload.rel_tol)));
    // An independent bisection (arithmetic midpoints) finds the same boundary.
    double good = s.overload.lo, bad = s.overload.hi;
    while (bad - good > 1e-3 * good) {
      const double mid = 0.5 * (good + bad);
      (divergesAt(p, mid) ? bad : good) = mid;
    }
    EXPECT_NEAR(f, good, s.overload.rel_tol * good) << "T2 = " << row.values[0];
  }
  // The map grows with T2 (the region of attraction widens).
  EXPECT_LT(r.rows[0].result.max_overload, r.rows[1].result.max_overload);
}

TEST(Sweep, FilesRoundTripAndShardsMerge) {
  SweepSpec s = paperSpec("anti_windup.T2=0.005:0.15:5", 2);
  s.axes.push_back(parseSweepAxis("controller.D=0.6:0.8:2"));
  const SweepResult whole = runSweep(s, {}, 2);
  const fs::path dir =
      fs::temp_directory_path() / ("fivebar-sweep-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<SweepResult> shards;
  for (int k = 0; k < 3; ++k) {
    SweepSpec sk = s;
    sk.shard_k = k;
    sk.shard_n = 3;
    const SweepResult r = runSweep(sk, {}, 2);
    EXPECT_EQ(r.definition_hash, whole.definition_hash);
    const std::string path =
        (dir / ("s" + std::to_string(k) + (k == 1 ? ".json" : ".csv"))).string();
    AtomicFile out(path);
    writeSweepFile(out, r);
    const SweepResult back = readSweepFile(path);
    EXPECT_EQ(sweepCsv(back), sweepCsv(r));
    shards.push_back(back);
  }
  const SweepResult merged = mergeSweeps({shards[2], shards[0], shards[1]});
  EXPECT_EQ(sweepCsv(merged), sweepCsv(whole));
  EXPECT_EQ(merged.skipped, whole.skipped);
  EXPECT_THROW(mergeSweeps({shards[0], shards[1]}), ParamError);             // missing
  EXPECT_THROW(mergeSweeps({shards[0], shards[1], shards[1]}), ParamError);  // twice
  SweepSpec other = s;
  other.base.controller.T_el = 0.002;  // another parameter set: another sweep
  other.shard_n = 3;
  other.shard_k = 2;
  EXPECT_NE(sweepHash(other), sweepHash(s));
  const ParamError e = errorOf([&] {
    mergeSweeps({shards[0], shards[1], runSweep(other, {}, 2)});
  });
  EXPECT_EQ(e.field(), "file 3");
  fs::remove_all(dir);
}

TEST(Sweep, ReadRefusesOtherFiles) {
  const fs::path f =
      fs::temp_directory_path() / ("fivebar-sweep-bad-" + std::to_string(::getpid()) + ".csv");
  writeFileAtomic(f.string(), "a,b\n1,2\n");
  EXPECT_THROW(readSweepFile(f.string()), ParamError);
  writeFileAtomic(f.string(), "{\"format\": \"fivebar-params\"}");
  EXPECT_THROW(readSweepFile(f.string()), ParamError);
  fs::remove(f);
  EXPECT_THROW(readSweepFile("/dev/zero"), ParamError);  // not a regular file: bounded reader
}

TEST(Sweep, ReadRefusesAForgedShardHead) {
  // A head line after the column header (it would escape the head's checks: "# shard 0/0"
  // divided by zero, "7/2" wrote past the merge's table) and a shard count beyond the bound (a
  // table of 2e9 entries) are refused as bad input, naming the field.
  SweepSpec s = paperSpec("anti_windup.T2=0.005:0.15:3", 1);
  const SweepResult r = runSweep(s, {}, 1);
  const std::string csv = sweepCsv(r);
  const fs::path f =
      fs::temp_directory_path() / ("fivebar-sweep-forged-" + std::to_string(::getpid()));
  const std::string c = f.string() + ".csv", j = f.string() + ".json";
  for (const char* tail : {"# shard 0/0\n", "# shard 7/2\n", "# points 0\n"}) {
    writeFileAtomic(c, csv + tail);
    const ParamError e = errorOf([&] { readSweepFile(c); });
    EXPECT_NE(std::string(e.field()).find("head"), std::string::npos) << e.what();
  }
  nlohmann::json big = sweepJson(r);
  big["shard"] = {{"k", 0}, {"n", 2000000000}};
  writeFileAtomic(j, big.dump());
  const ParamError e = errorOf([&] { readSweepFile(j); });
  EXPECT_NE(std::string(e.what()).find("shard"), std::string::npos) << e.what();
  SweepResult forged = r;
  forged.shard_n = 0;
  EXPECT_THROW(mergeSweeps({forged}), ParamError);
  fs::remove(c);
  fs::remove(j);
}

}  // namespace
