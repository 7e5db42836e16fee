// `fivebar sweep` and `fivebar sweep merge` run as a user runs them (through the shell, in a
// scratch directory): a row equals `fivebar run --metrics` of the same set bit for bit, the
// points left out by a cross-field bound, an unknown path (exit 2), shards and their merge.

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params/param_json.hpp"
#include "core/params/schema.hpp"
#include "tests/robustness/robustness_support.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The scratch directory and child runs of the robustness suite (a timeout, bounded output).
using fivebar::robustness::Scratch;

struct Result {
  int code = -1;
  std::string out;  ///< stdout and stderr
};

/// Runs `fivebar ARGS` in the scratch directory, stderr with stdout.
Result cli(const Scratch& s, const std::string& args) {
  const fivebar::robustness::RunResult r = s.run("'" FIVEBAR_CLI "' " + args + " 2>&1");
  return {r.timedOut || r.signal ? -1 : r.code, r.out};
}

/// A CSV of fivebar sweep: its columns and rows (no quoted commas in the number cells; the
/// reason may be quoted and is compared as text).
struct Csv {
  std::vector<std::string> cols;
  std::vector<std::map<std::string, std::string>> rows;
};

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool q = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (q && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"';
      ++i;
    } else if (c == '"') {
      q = !q;
    } else if (c == ',' && !q) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

Csv parseCsv(const std::string& text) {
  Csv c;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = splitCsv(line);
    if (c.cols.empty()) {
      c.cols = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < cells.size() && i < c.cols.size(); ++i) row[c.cols[i]] = cells[i];
    c.rows.push_back(row);
  }
  return c;
}

double cellNumber(const std::string& s) {
  double v = NAN;
  std::from_chars(s.data(), s.data() + s.size(), v);
  return v;
}

/// The same double, bit for bit.
bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/// A parameter set with T1 = 100 ms (T2 may then go to 60 ms).
std::string baseParams() {
  fivebar::ParamSet p;
  p.anti_windup.T1 = 0.1;
  return fivebar::toJson(p).dump(2);
}

const char* kSweep2D =
    "sweep --params base.json --mode awca --plant model --scenario severe "
    "--vary anti_windup.T2=0.005:0.04:3 --vary controller.D=0.6:0.8:2 --quiet";

TEST(SweepCli, RowsEqualFivebarRunBitForBit) {
  Scratch s;
  s.write("base.json", baseParams());
  const Result r = cli(s, std::string(kSweep2D) + " --out sweep.csv");
  ASSERT_EQ(r.code, 0) << r.out;
  const Csv csv = parseCsv(s.read("sweep.csv"));
  ASSERT_EQ(csv.rows.size(), 6u);
  bool sawDiverged = false, sawRun = false;
  for (std::size_t i : {0u, 3u, 5u}) {
    const auto& row = csv.rows[i];
    fivebar::ParamSet p;
    p.anti_windup.T1 = 0.1;
    fivebar::setNumber(p, "anti_windup.T2", cellNumber(row.at("anti_windup.T2")));
    fivebar::setNumber(p, "controller.D", cellNumber(row.at("controller.D")));
    s.write("p.json", fivebar::toJson(p).dump(2));
    const Result rr =
        cli(s, "run --params p.json --mode awca --plant model --scenario severe --metrics m.json");
    ASSERT_EQ(rr.code, 0) << rr.out;
    const json m = json::parse(s.read("m.json")).at("metrics");
    ASSERT_EQ(row.at("diverged") == "1", m.at("diverged").get<bool>()) << i;
    if (m.at("diverged").get<bool>()) {
      sawDiverged = true;
      EXPECT_EQ(row.at("reason"), m.at("reason").get<std::string>());
      EXPECT_TRUE(sameBits(cellNumber(row.at("t_diverged")), m.at("t_diverged").get<double>()));
      continue;
    }
    sawRun = true;
    for (const char* k : {"d_max", "area", "d_lat_max", "dxd_max", "delta_max", "u_peak",
                          "cycle_time", "t_sat", "overshoot"}) {
      ASSERT_FALSE(m.at(k).is_null()) << k;
      EXPECT_TRUE(sameBits(cellNumber(row.at(k)), m.at(k).get<double>()))
          << "point " << i << " " << k << ": " << row.at(k) << " vs " << m.at(k).dump();
    }
  }
  EXPECT_TRUE(sawDiverged);  // T2 = 5 ms diverges on severe
  EXPECT_TRUE(sawRun);
}

TEST(SweepCli, CrossFieldViolationsLeftOutAndCounted) {
  Scratch s;
  s.write("base.json", baseParams());
  const Result r =
      cli(s,
          "sweep --params base.json --scenario paper --vary anti_windup.T2=0.05:0.15:3 --quiet "
          "--out o.json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("2 points left out"), std::string::npos) << r.out;
  const json j = json::parse(s.read("o.json"));
  EXPECT_EQ(j.at("skipped"), 2);
  EXPECT_EQ(j.at("points"), 3);
  ASSERT_EQ(j.at("rows").size(), 1u);
  EXPECT_EQ(j.at("rows")[0].at("anti_windup.T2"), 0.05);
}

TEST(SweepCli, UnknownPathRefusedNamingIt) {
  Scratch s;
  const Result r = cli(s, "sweep --vary controller.Dx=0.5:1:3 --out o.csv");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("controller.Dx"), std::string::npos) << r.out;
  EXPECT_TRUE(s.read("o.csv").empty());  // nothing written
  const Result out = cli(s, "sweep --vary anti_windup.T2=0.001:0.002:2 --out /dev/null/x.csv");
  EXPECT_NE(out.code, 0);
  // The output may not be an input.
  s.write("base.json", baseParams());
  const Result same =
      cli(s, "sweep --params base.json --vary anti_windup.T2=0.001:0.002:2 --out base.json");
  EXPECT_EQ(same.code, 2) << same.out;
  EXPECT_EQ(s.read("base.json"), baseParams());
}

TEST(SweepCli, ShardsMergedEqualTheWholeSweepAndOthersAreRefused) {
  Scratch s;
  s.write("base.json", baseParams());
  ASSERT_EQ(cli(s, std::string(kSweep2D) + " --out whole.csv").code, 0);
  for (int k = 0; k < 3; ++k) {
    const std::string name = std::string(k == 0 ? "s0.csv" : k == 1 ? "s1.csv" : "s2.json");
    const Result r =
        cli(s, std::string(kSweep2D) + " --shard " + std::to_string(k) + "/3 --out " + name);
    ASSERT_EQ(r.code, 0) << r.out;
  }
  const Result m = cli(s, "sweep merge merged.csv s2.json s0.csv s1.csv");
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_EQ(s.read("merged.csv"), s.read("whole.csv"));  // row for row, byte for byte
  const Csv a = parseCsv(s.read("merged.csv")), b = parseCsv(s.read("whole.csv"));
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.rows.size(), 6u);
  // Missing and duplicate shards.
  const Result missing = cli(s, "sweep merge x.csv s0.csv s1.csv");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("shard(s) 2 missing"), std::string::npos) << missing.out;
  EXPECT_EQ(cli(s, "sweep merge x.csv s0.csv s1.csv s1.csv").code, 2);
  // A shard of another sweep (another range of T2) is refused, naming the file.
  ASSERT_EQ(cli(s,
                "sweep --params base.json --mode awca --plant model --scenario severe "
                "--vary anti_windup.T2=0.005:0.05:3 --vary controller.D=0.6:0.8:2 --quiet "
                "--shard 2/3 --out other.csv")
                .code,
            0);
  const Result other = cli(s, "sweep merge x.csv s0.csv s1.csv other.csv");
  EXPECT_EQ(other.code, 2) << other.out;
  EXPECT_NE(other.out.find("other.csv"), std::string::npos) << other.out;
  EXPECT_NE(other.out.find("another sweep"), std::string::npos) << other.out;
  EXPECT_TRUE(s.read("x.csv").empty());  // no merge written
}

}  // namespace
