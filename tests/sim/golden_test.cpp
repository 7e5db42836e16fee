// The golden runs: every built-in scenario with every mode on the ideal and model plants (and a
// few option variants, and two Bullet runs), each run's whole trace (every column, bit for bit)
// and its metrics, against hashes stored from the code before a structural change. A refactor
// must leave every run bit-identical; a change of behaviour must regenerate the file on purpose:
//   FIVEBAR_GOLDEN_UPDATE=1 build/release/tests/test_sim --gtest_filter='Golden.*'
// writes tests/data/golden_runs.json (then say why in the commit).
// The parameter sets are described as JSON patches of the default set, so that the recipe does
// not depend on the C++ API of the day; the stored parameter files check that files written by
// the earlier code still load with an unchanged hash.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/common/sha256.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"
#include "core/sim/simulator.hpp"

namespace fivebar {
namespace {

using nlohmann::json;

const std::string kGoldenFile = std::string(FIVEBAR_SOURCE_DIR) + "/tests/data/golden_runs.json";

struct GoldenCase {
  std::string name;
  json patch;  ///< merged into toJson(ParamSet{}) (RFC 7386 merge patch)
};

std::vector<GoldenCase> goldenCases() {
  const std::vector<std::string> modes{"linear",   "saturated", "awcs",  "awca",
                                       "clamping", "backcalc",  "vector"};
  std::vector<GoldenCase> cases;
  const std::string arc = std::string(FIVEBAR_SOURCE_DIR) + "/resources/scenarios/arc-demo.json";
  for (const std::string plant : {"ideal", "model"}) {
    for (const std::string scen : {"paper", "mild", "severe", "arc-demo"}) {
      for (const std::string& mode : modes) {
        json patch{{"anti_windup", {{"mode", mode}}}, {"plant", {{"type", plant}}}};
        if (scen == "arc-demo")
          patch["scenario"] = {{"builtin", "custom"}, {"file", arc}, {"speed_factor", 1.5}};
        else
          patch["scenario"] = {{"builtin", scen}};
        cases.push_back({scen + "/" + mode + "/" + plant, patch});
      }
    }
  }
  // Every option that is a name today, once each, on the paper scenario with every mode.
  const std::vector<std::pair<std::string, json>> variants{
      {"gamma_rest=zero", {{"anti_windup", {{"gamma_rest", "zero"}}}}},
      {"k_select=dominant",
       {{"anti_windup", {{"k_select", "dominant"}}}, {"scenario", {{"speed_factor", 1.2}}}}},
      {"backward_euler", {{"controller", {{"discretization", "backward_euler"}}}}},
      {"torque_limits",
       {{"saturation", {{"mode", "torque"}}}, {"robot", {{"tau_max", {4.0, 3.5}}}}}},
      {"no_feedforward",
       {{"controller", {{"velocity_feedforward", false}, {"acceleration_feedforward", false}}}}},
      {"custom_cycloidal",
       {{"scenario",
         {{"builtin", "custom"},
          {"start", {0.05, 0.3}},
          {"speed_factor", 1.2},
          {"segments",
           {{{"type", "rest"}, {"duration", 0.02}},
            {{"type", "line"},
             {"to", {-0.1, 0.36}},
             {"peak_accel", 30.0},
             {"profile", "cycloidal"}},
            {{"type", "arc"}, {"center", {-0.05, 0.36}}, {"angle", -2.0}, {"peak_accel", 28.0}},
            {{"type", "rest"}, {"duration", 0.1}}}}}}}},
  };
  for (const auto& [vname, vpatch] : variants)
    for (const std::string& mode : modes) {
      json patch = vpatch;
      patch["anti_windup"]["mode"] = mode;
      patch["plant"]["type"] = "model";
      cases.push_back({"variant:" + vname + "/" + mode, patch});
    }
  for (const std::string mode : {"awcs", "awca"})
    cases.push_back(
        {"paper/" + mode + "/bullet-mismatch",
         {{"anti_windup", {{"mode", mode}}},
          {"plant",
           {{"type", "bullet"},
            {"mismatch",
             {{"payload", 0.1}, {"viscous_active", 0.01}, {"coulomb_active", 0.02}}}}}}});
  return cases;
}

ParamSet caseParams(const GoldenCase& c) {
  json j = toJson(ParamSet{});
  j.merge_patch(c.patch);
  ParamSet p = paramsFromJson(j);
  resolveScenarioFile(p);
  return p;
}

std::string hexFloat(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%a", v);
  return b;
}

/// The columns the golden runs were stored with: those before the governor's sdot (issue #15
/// added sdot, always 1 without the governor, and the metric overshoot; the stored runs hold
/// neither, so the record leaves them out and the earlier columns and metrics stay compared
/// bit for bit).
constexpr int kGoldenCols = kSdot;

json goldenMetrics(const Metrics& m) {
  json j = toJson(m);
  j.erase("overshoot");
  if (j.contains("units")) j["units"].erase("overshoot");
  if (j.contains("parts"))
    for (json& part : j["parts"]) part.erase("overshoot");
  return j;
}

json runRecord(const GoldenCase& c) {
  const RunResult r = simulate(caseParams(c));
  const Trace& t = r.trace;
  std::string bytes;
  bytes.reserve(t.rows.size() * kGoldenCols * sizeof(double));
  for (const Trace::Row& row : t.rows) {
    EXPECT_EQ(row[kSdot], 1.0) << c.name;
    bytes.append(reinterpret_cast<const char*>(row.data()), kGoldenCols * sizeof(double));
  }
  json samples = json::object();
  if (!t.rows.empty()) {
    for (size_t i : {size_t{0}, t.rows.size() / 3, 2 * t.rows.size() / 3, t.rows.size() - 1}) {
      json row = json::array();
      for (int k = 0; k < kGoldenCols; ++k) row.push_back(hexFloat(t.rows[i][k]));
      samples[std::to_string(i)] = row;
    }
  }
  const json metrics = goldenMetrics(r.metrics);
  return {{"name", c.name},
          {"rows", t.rows.size()},
          {"trace_sha256", sha256Hex(bytes)},
          {"metrics_sha256", sha256Hex(metrics.dump())},
          {"metrics", metrics},
          {"samples", samples}};
}

/// Parameter sets as files, with the hash of their canonical form.
std::vector<GoldenCase> goldenFiles() {
  std::vector<GoldenCase> files;
  files.push_back({"default", json::object()});
  for (const GoldenCase& c : goldenCases())
    if (c.name.rfind("variant:", 0) == 0 && c.name.size() > 5 &&
        c.name.substr(c.name.size() - 5) == "/awca")
      files.push_back(c);
  return files;
}

TEST(Golden, EveryBuiltInRunIsBitIdentical) {
  const std::vector<GoldenCase> cases = goldenCases();
  if (std::getenv("FIVEBAR_GOLDEN_UPDATE")) {
    json out{
        {"about", "tests/sim/golden_test.cpp: regenerate only for an intended change of behaviour"},
        {"runs", json::array()},
        {"files", json::array()}};
    for (const GoldenCase& c : cases) out["runs"].push_back(runRecord(c));
    for (const GoldenCase& f : goldenFiles()) {
      json j = toJson(ParamSet{});
      j.merge_patch(f.patch);
      const ParamSet p = paramsFromJson(j);
      out["files"].push_back(
          {{"name", f.name}, {"text", toJson(p).dump(2) + "\n"}, {"hash", paramsHash(p)}});
    }
    std::ofstream(kGoldenFile) << out.dump(1) << "\n";
    GTEST_SKIP() << "wrote " << kGoldenFile;
  }
  std::ifstream in(kGoldenFile);
  ASSERT_TRUE(in) << kGoldenFile;
  const json golden = json::parse(in);
  ASSERT_EQ(golden.at("runs").size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    const json& want = golden["runs"][i];
    ASSERT_EQ(want.at("name"), cases[i].name);
    const json got = runRecord(cases[i]);
    EXPECT_EQ(got["rows"], want["rows"]) << cases[i].name;
    EXPECT_EQ(got["metrics"], want["metrics"]) << cases[i].name;
    EXPECT_EQ(got["samples"], want["samples"]) << cases[i].name;
    EXPECT_EQ(got["trace_sha256"], want["trace_sha256"]) << cases[i].name;
    EXPECT_EQ(got["metrics_sha256"], want["metrics_sha256"]) << cases[i].name;
  }
}

// A metrics-only run (no trace, no row sink: what sweeps run) builds no rows; its metrics must be
// the stored ones all the same.
TEST(Golden, MetricsOnlyRunsGiveTheStoredMetrics) {
  if (std::getenv("FIVEBAR_GOLDEN_UPDATE")) GTEST_SKIP() << "the file is being written";
  const std::vector<GoldenCase> cases = goldenCases();
  std::ifstream in(kGoldenFile);
  ASSERT_TRUE(in) << kGoldenFile;
  const json golden = json::parse(in);
  ASSERT_EQ(golden.at("runs").size(), cases.size());
  RunOptions metricsOnly;
  metricsOnly.keep_trace = false;
  for (size_t i = 0; i < cases.size(); ++i) {
    const json& want = golden["runs"][i];
    const RunResult r = simulate(caseParams(cases[i]), {}, {}, true, metricsOnly);
    EXPECT_TRUE(r.trace.rows.empty()) << cases[i].name;
    EXPECT_EQ(r.samples, want.at("rows").get<long>()) << cases[i].name;
    EXPECT_EQ(goldenMetrics(r.metrics), want["metrics"]) << cases[i].name;
    EXPECT_EQ(sha256Hex(goldenMetrics(r.metrics).dump()), want["metrics_sha256"]) << cases[i].name;
    // The metrics the stored runs do not hold (overshoot): those of the traced run, bit for bit
    // (for every tenth case: a traced run costs its memory).
    if (i % 10 == 0) EXPECT_EQ(toJson(r.metrics), toJson(simulate(caseParams(cases[i])).metrics));
  }
}

TEST(Golden, ParameterFilesOfTheEarlierCodeLoadWithTheirHash) {
  std::ifstream in(kGoldenFile);
  ASSERT_TRUE(in) << kGoldenFile;
  const json golden = json::parse(in);
  ASSERT_GE(golden.at("files").size(), 2u);
  for (const json& f : golden["files"]) {
    const ParamSet p =
        paramsFromText(f.at("text").get<std::string>(), f.at("name").get<std::string>());
    EXPECT_EQ(paramsHash(p), f.at("hash").get<std::string>()) << f["name"];
    EXPECT_EQ(toJson(p).dump(2) + "\n", f.at("text").get<std::string>()) << f["name"];
  }
}

}  // namespace
}  // namespace fivebar
