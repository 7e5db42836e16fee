// `fivebar run --trace` streams the rows to the file as the run produces them (issue #13): the
// file must be the same bytes as the whole trace's CSV written at once, and as the printf
// formatting the CSV always had ("%.17g", "%d" for k, segment and part; kept here as the
// reference); a writer destroyed before commit() (a failed run) leaves neither the target
// changed nor a temporary behind.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "core/io/trace_file.hpp"
#include "core/sim/simulator.hpp"

namespace fivebar {
namespace {

namespace fs = std::filesystem;

std::string printfCsv(const Trace& tr) {
  std::string s;
  const auto& names = traceColumnNames();
  for (int c = 0; c < kNumCols; ++c) s += std::string(names[c]) + (c + 1 < kNumCols ? "," : "\n");
  char buf[64];
  for (const Trace::Row& r : tr.rows)
    for (int c = 0; c < kNumCols; ++c) {
      if (c == kK || c == kSegment || c == kPart)
        std::snprintf(buf, sizeof buf, "%d", static_cast<int>(r[c]));
      else
        std::snprintf(buf, sizeof buf, "%.17g", r[c]);
      s += buf;
      s += c + 1 < kNumCols ? ',' : '\n';
    }
  return s;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

struct TempDir {
  fs::path dir;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "fivebar-trace-XXXXXX").string();
    if (!::mkdtemp(t.data())) throw std::runtime_error("mkdtemp");
    dir = t;
  }
  ~TempDir() { fs::remove_all(dir); }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {}));
  }
};

TEST(TraceStream, StreamedFileIsTheWholeTracesCsv) {
  ParamSet p;
  p.scenario.builtin = ScenarioKind::Severe;
  p.plant.type = PlantType::Model;
  const RunResult kept = simulate(p);
  ASSERT_GT(kept.trace.size(), 1000u);
  TempDir d;
  const fs::path path = d.dir / "trace.csv";
  {
    TraceCsvWriter w(path.string());
    RunOptions o;
    o.keep_trace = false;
    o.row_sink = [&w](const Trace::Row& r) { w.row(r); };
    const RunResult streamed = simulate(p, {}, {}, true, o);
    EXPECT_EQ(w.rows(), streamed.samples);
    w.commit();
  }
  const std::string file = slurp(path);
  EXPECT_EQ(file, kept.trace.csv());
  EXPECT_EQ(file, printfCsv(kept.trace));
  EXPECT_EQ(d.entries(), 1u) << "only the trace, no temporary";
}

TEST(TraceStream, RowsFormatAsPrintfDoesForAnyDouble) {
  // Every bit pattern: NaN, infinities, denormals, -0, huge and tiny numbers.
  std::mt19937_64 rng(5);
  Trace tr;
  for (int i = 0; i < 4000; ++i) {
    Trace::Row r{};
    for (int c = 0; c < kNumCols; ++c) {
      if (c == kK || c == kSegment || c == kPart) {
        r[c] = static_cast<double>(static_cast<int>(rng() % 200001) - 100000);
      } else {
        const std::uint64_t bits = rng();
        std::memcpy(&r[c], &bits, sizeof bits);
      }
    }
    tr.rows.push_back(r);
  }
  tr.rows[0][kX] = -0.0;
  tr.rows[0][kY] = 5e-324;
  tr.rows[0][kT] = 2.5e-4;
  EXPECT_EQ(tr.csv(), printfCsv(tr));
}

TEST(TraceStream, AnUncommittedWriterLeavesTheTargetAndNoTemporary) {
  TempDir d;
  const fs::path path = d.dir / "trace.csv";
  { std::ofstream(path) << "old contents\n"; }
  {
    TraceCsvWriter w(path.string());
    Trace::Row r{};
    for (int i = 0; i < 100000; ++i) w.row(r);  // more than one buffer's worth reaches the disk
    // The rows go to the atomic writer's unnamed temporary (O_TMPFILE): nothing else is visible.
    EXPECT_EQ(d.entries(), 1u) << "only the old target while the rows are written";
  }
  EXPECT_EQ(slurp(path), "old contents\n");
  EXPECT_EQ(d.entries(), 1u);
  // A directory that cannot take the temporary: the system's reason.
  try {
    TraceCsvWriter w((d.dir / "no-such-dir" / "t.csv").string());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOENT)), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fivebar
