// The `fivebar` command line tool, run as a user runs it (through the shell, in a scratch
// directory): exit codes (0 success, 2 bad input with a message naming the field), the trace CSV
// and metrics JSON of `run`, the JSON of `compare`, `--help` of every command.

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/params/param_json.hpp"
#include "core/params/param_set.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Result {
  int code = -1;
  std::string out;  ///< stdout and stderr
};

/// A scratch directory for one test, removed at the end.
class Scratch {
 public:
  Scratch() {
    std::string tmpl = (fs::temp_directory_path() / "fivebar-cli-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path operator/(const std::string& name) const { return dir_ / name; }
  /// Runs `fivebar ARGS` in the directory; captures stdout and stderr together.
  Result run(const std::string& args) const {
    const std::string cmd = "cd '" + dir_.string() + "' && '" FIVEBAR_CLI "' " + args + " 2>&1";
    Result r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
    const int status = ::pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
  }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
  }
  std::string read(const std::string& name) const {
    std::ifstream f(dir_ / name, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }

 private:
  fs::path dir_;
};

TEST(Cli, ParamsPrintsValidJsonThatRunAccepts) {
  Scratch s;
  const Result r = s.run("params");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(r.out);  // throws (fails the test) on anything but JSON
  EXPECT_EQ(j.at("format"), "fivebar-params");
  EXPECT_EQ(j.at("version"), 1);
  EXPECT_EQ(j, fivebar::toJson(fivebar::ParamSet{}));
  // The shipped copy is the same.
  std::ifstream shipped(fs::path(FIVEBAR_SOURCE_DIR) / "resources/params/default.json");
  EXPECT_EQ(json::parse(shipped), j);
  s.write("p.json", r.out);
  const Result run = s.run("run --params p.json --plant ideal");
  EXPECT_EQ(run.code, 0) << run.out;
  EXPECT_NE(run.out.find("mode awca, plant ideal"), std::string::npos) << run.out;
}

TEST(Cli, RunWritesTraceAndMetrics) {
  Scratch s;
  const Result r = s.run("run --mode awca --plant ideal --trace t.csv --metrics m.json");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string csv = s.read("t.csv");
  const std::string head =
      "t,x_ref,y_ref,vx_ref,vy_ref,ax_ref,ay_ref,x,y,vx,vy,u_x,u_y,v_x,v_y,d,q1,q2,tau1,tau2,k";
  ASSERT_EQ(csv.compare(0, head.size(), head), 0) << csv.substr(0, 200);
  EXPECT_TRUE(csv.size() == head.size() || csv[head.size()] == ',' || csv[head.size()] == '\n');
  // Every row has the header's number of fields, and there is one row per sample.
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  const auto nf = fields(line);
  size_t rows = 0;
  double lastT = -1;
  while (std::getline(lines, line)) {
    ASSERT_EQ(fields(line), nf) << "row " << rows;
    const double t = std::stod(line.substr(0, line.find(',')));
    EXPECT_GT(t, lastT);
    lastT = t;
    ++rows;
  }
  EXPECT_NE(r.out.find(std::to_string(rows) + " samples"), std::string::npos) << r.out;
  EXPECT_GT(rows, 3000u);
  const json m = json::parse(s.read("m.json"));
  EXPECT_EQ(m.at("mode"), "awca");
  EXPECT_EQ(m.at("plant"), "ideal");
  EXPECT_EQ(m.at("params_hash").get<std::string>().size(), 64u);
  const json& mm = m.at("metrics");
  EXPECT_FALSE(mm.at("diverged").get<bool>());
  EXPECT_GT(mm.at("d_max").get<double>(), 0);
  EXPECT_LT(mm.at("d_lat_max").get<double>(), 1e-6);  // awca keeps to the path (ideal plant)
  EXPECT_GT(mm.at("t_sat").get<double>(), 0);
  EXPECT_TRUE(mm.at("cycle_time").is_number());
  // No temp files are left behind.
  for (const auto& e : fs::directory_iterator(s / ""))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos);
}

TEST(Cli, DivergedRunIsReportedNotFailed) {
  Scratch s;
  const Result r = s.run("run --mode saturated --plant ideal --metrics m.json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("DIVERGED"), std::string::npos) << r.out;
  const json m = json::parse(s.read("m.json")).at("metrics");
  EXPECT_TRUE(m.at("diverged").get<bool>());
  EXPECT_TRUE(m.at("t_diverged").is_number());
  EXPECT_FALSE(m.contains("d_max"));
}

struct BadFile {
  std::string name, text, expect;  ///< what the message must contain (the field, or line/column)
};

TEST(Cli, BadParameterFilesExitTwoNamingTheField) {
  Scratch s;
  const std::vector<BadFile> cases{
      {"typo", R"({"controller": {"Tss": 0.00025}})", "controller.Tss"},
      {"section-typo", R"({"anti-windup": {}})", "anti-windup"},
      {"string", R"({"controller": {"D": "0.7"}})", "controller.D"},
      {"null", R"({"anti_windup": {"T1": null}})", "anti_windup.T1"},
      {"overflow", R"({"controller": {"Ts": 1e999}})", "controller.Ts"},
      {"t2", R"({"anti_windup": {"T1": 0.005, "T2": 0.005}})", "anti_windup.T2"},
      {"negative", R"({"robot": {"masses": [{"body": "rod", "m": -0.1}]}})", "robot.masses[0].m"},
      {"negative-bound", R"({"saturation": {"u_max": [25, -25]}})", "saturation.u_max[1]"},
      {"type", R"({"controller": {"velocity_feedforward": "yes"}})",
       "controller.velocity_feedforward"},
      {"int", R"({"plant": {"substeps": 1.5}})", "plant.substeps"},
      {"version", R"({"version": 2})", "version"},
      {"mode", R"({"anti_windup": {"mode": "awcz"}})", "anti_windup.mode"},
      {"malformed", "{\n  \"controller\": {\n    \"D\": 0.7,\n  }\n}\n", "line 4, column 3"},
  };
  for (const BadFile& c : cases) {
    const std::string file = c.name + ".json";
    s.write(file, c.text);
    for (const std::string cmd : {"run --plant ideal --params ", "compare --params "}) {
      const Result r = s.run(cmd + file);
      EXPECT_EQ(r.code, 2) << cmd << file << ": " << r.out;
      EXPECT_NE(r.out.find(c.expect), std::string::npos) << cmd << file << ": " << r.out;
      EXPECT_NE(r.out.find("bad input"), std::string::npos) << cmd << file << ": " << r.out;
    }
  }
  // A missing file, a bad option value, a scenario leaving the workspace: bad input as well.
  Result r = s.run("run --params none.json");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("none.json"), std::string::npos) << r.out;
  r = s.run("run --mode awcz");
  EXPECT_EQ(r.code, 2) << r.out;
  // The option is named as given on the command line, with the names it takes and the value.
  EXPECT_NE(r.out.find("--mode"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("one of linear, saturated, awcs, awca"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"awcz\""), std::string::npos) << r.out;
  s.write("far.json", R"({"format": "fivebar-scenario", "version": 1, "start": [0.1, 0.25],
    "segments": [{"type": "line", "to": [0.0, 0.4], "peak_accel": 10}, {"type": "line", "to": [0.0, 0.7], "peak_accel": 10}]})");
  r = s.run("run --plant ideal --scenario far.json");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("scenario.segments[1]"), std::string::npos) << r.out;
  r = s.run("frobnicate");
  EXPECT_EQ(r.code, 2) << r.out;
}

std::vector<std::string> subcommands(const std::string& help) {
  // CLI11: a "Subcommands:" (or "SUBCOMMANDS:") header, then one "  name   description" per line.
  std::vector<std::string> names;
  std::istringstream in(help);
  std::string line;
  bool inList = false;
  while (std::getline(in, line)) {
    if (line.find("ubcommands:") != std::string::npos ||
        line.find("UBCOMMANDS:") != std::string::npos) {
      inList = true;
      continue;
    }
    if (!inList) continue;
    if (line.empty() || line[0] != ' ') {
      inList = false;
      continue;
    }
    std::istringstream w(line);
    std::string name;
    w >> name;
    if (!name.empty()) names.push_back(name);
  }
  return names;
}

TEST(Cli, HelpOfEveryCommandExitsZero) {
  Scratch s;
  const Result top = s.run("--help");
  ASSERT_EQ(top.code, 0) << top.out;
  const std::vector<std::string> names = subcommands(top.out);
  const std::set<std::string> have(names.begin(), names.end());
  for (const std::string need : {"params", "run", "compare"})
    EXPECT_TRUE(have.count(need)) << need << "\n" << top.out;
  for (const std::string& n : names) {
    const Result r = s.run(n + " --help");
    EXPECT_EQ(r.code, 0) << n << ": " << r.out;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << n << ": " << r.out;
    EXPECT_NE(r.out.find(n), std::string::npos) << n << ": " << r.out;
  }
  // `run --help` documents its options.
  const Result run = s.run("run --help");
  for (const std::string opt :
       {"--params", "--mode", "--plant", "--scenario", "--trace", "--metrics"})
    EXPECT_NE(run.out.find(opt), std::string::npos) << opt;
}

TEST(Cli, CompareJsonHasEveryMode) {
  Scratch s;
  for (const std::string plant : {"ideal", "model"}) {
    const Result r = s.run("compare --plant " + plant + " --json c.json");
    ASSERT_EQ(r.code, 0) << r.out;
    const json j = json::parse(s.read("c.json"));
    EXPECT_EQ(j.at("plant"), plant);
    EXPECT_EQ(j.at("scenario"), "paper");
    EXPECT_EQ(j.at("params_hash").get<std::string>().size(), 64u);
    std::vector<std::string> modes;
    for (const json& run : j.at("runs")) {
      modes.push_back(run.at("mode"));
      const json& m = run.at("metrics");
      if (m.at("diverged").get<bool>()) {
        EXPECT_TRUE(m.at("t_diverged").is_number());
        EXPECT_FALSE(m.contains("area"));
      } else {
        for (const char* k : {"d_max", "area", "d_lat_max", "dxd_max", "delta_max", "t_sat"})
          EXPECT_TRUE(m.at(k).is_number()) << run.at("mode") << " " << k;
      }
    }
    std::vector<std::string> allNames;
    for (const fivebar::AwMode m : fivebar::allModes()) allNames.push_back(fivebar::name(m));
    EXPECT_EQ(modes, allNames);
    // The Fig. 14 headline through the tool: awca keeps to the path, awcs does not.
    const auto metric = [&](const std::string& mode, const char* k) {
      for (const json& run : j.at("runs"))
        if (run.at("mode") == mode) return run.at("metrics").at(k).get<double>();
      return -1.0;
    };
    EXPECT_LE(metric("awca", "d_lat_max"), 0.05 * metric("awcs", "d_lat_max")) << plant;
    // The table names every mode too.
    for (const std::string& m : allNames) EXPECT_NE(r.out.find(m), std::string::npos) << m;
  }
  // --modes restricts the set.
  const Result r =
      s.run("compare --plant ideal --modes linear,awca --normalize linear --json c2.json");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(s.read("c2.json"));
  ASSERT_EQ(j.at("runs").size(), 2u);
  EXPECT_EQ(j.at("runs")[1].at("mode"), "awca");
  EXPECT_EQ(j.at("normalized_to"), "linear");
}

}  // namespace

namespace {

// `fivebar params --preset`, `--list-presets`, `--schema`, and `fivebar workspace` (issue 12).
TEST(Cli, PresetsAreNamedPartialSetsOfTheCore) {
  Scratch s;
  const Result list = s.run("params --list-presets");
  ASSERT_EQ(list.code, 0) << list.out;
  for (const char* n : {"paper", "mild", "severe", "nosat"})
    EXPECT_NE(list.out.find(std::string(n) + "\t"), std::string::npos) << n;
  // A preset changes only its own fields of the set it is applied to.
  s.write("start.json",
          R"({"controller": {"D": 0.9}, "scenario": {"builtin": "mild", "speed_factor": 1.4}})");
  const Result r = s.run("params --params start.json --preset severe");
  ASSERT_EQ(r.code, 0) << r.out;
  const fivebar::ParamSet p = fivebar::paramsFromText(r.out, "stdout");
  EXPECT_EQ(p.controller.D, 0.9);
  EXPECT_EQ(p.scenario.builtin, fivebar::ScenarioKind::Severe);
  EXPECT_EQ(p.scenario.speed_factor, 1.0);
  EXPECT_EQ(p.saturation.u_max[0], 25.0);
  const Result bad = s.run("params --preset bogus");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("preset"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("\"bogus\""), std::string::npos) << bad.out;
}

TEST(Cli, SchemaListsEveryFieldWithUnitBoundsAndMeaning) {
  Scratch s;
  const Result r = s.run("params --schema");
  ASSERT_EQ(r.code, 0) << r.out;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  bool t2 = false;
  for (const json& f : j) {
    EXPECT_FALSE(f.at("meaning").get<std::string>().empty()) << f.at("path");
    if (f.at("path") == "anti_windup.T2") {
      t2 = true;
      EXPECT_EQ(f.at("unit"), "s");
      EXPECT_EQ(f.at("cross")[0].at("other"), "anti_windup.T1");
    }
  }
  EXPECT_TRUE(t2);
}

TEST(Cli, WorkspacePrintsTheBoundary) {
  Scratch s;
  const Result r = s.run("workspace --csv b.csv --json b.json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("bounding box"), std::string::npos) << r.out;
  const json j = json::parse(s.read("b.json"));
  EXPECT_GT(j.at("area").get<double>(), 0.01);  // the default five-bar reaches some 0.1 m^2
  EXPECT_GT(j.at("polylines").size(), 0u);
  // The paper scenario's start point lies inside the box.
  EXPECT_LT(j.at("lo")[0].get<double>(), 0.10);
  EXPECT_GT(j.at("hi")[1].get<double>(), 0.25);
  EXPECT_NE(s.read("b.csv").find("polyline,x,y\n0,"), std::string::npos);
  EXPECT_EQ(s.run("workspace --grid 3").code, 2);
}

}  // namespace
