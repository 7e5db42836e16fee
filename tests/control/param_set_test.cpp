// Parameter sets (core/io): the JSON format of version 1 round-trips exactly; every kind of bad
// input is a ParamError naming the field; writing is atomic. The shipped example files
// (resources/) are valid and the field reference (docs/parameters.md) covers every field.

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include "control_test_util.hpp"
#include "core/common/error.hpp"
#include "core/control/trajectory.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"

namespace fivebar {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// A parameter set with every field away from its default (and awkward doubles).
ParamSet everythingChanged() {
  ParamSet p;
  RobotParams& r = p.robot;
  r.A = {Vec2(-0.11, 0.01), Vec2(0.1 + 0.2, -0.005)};
  r.crank = {0.26, 0.24};
  r.rod = {0.36, 1.0 / 3.0};
  r.working_mode = {-1, +1};
  r.assembly_mode = -1;
  r.masses = {{"a", Body::Crank, 0, 0.5, 0.3},
              {"b", Body::Rod, 1, 0.25, 0.1},
              {"c", Body::EndEffector, 0, 1.0, 0.7}};
  r.I_m = 6.5e-4;
  r.tau_max = {15, 18.5};
  r.gravity = Vec2(0.0, -9.81);
  r.min_leg_sin = 0.07;
  r.min_rod_sin = 0.06;
  ControllerParams& c = p.controller;
  c.D = 0.8;
  c.T_el = 1.2e-3;
  c.Ts = 2e-4;
  c.discretization = Discretization::BackwardEuler;
  c.velocity_feedforward = false;
  c.acceleration_feedforward = false;
  AntiWindupParams& a = p.anti_windup;
  a.mode = AwMode::Backcalc;
  a.T1 = 8e-3;
  a.T2 = 2.1e-3;
  a.gamma_rest = GammaRest::Zero;
  a.k_select = KSelect::Dominant;
  a.gamma_max = 5.5;
  a.T_t = 5e-3;
  p.saturation.u_max = {20, 30.25};
  p.saturation.mode = SaturationMode::Torque;
  ScenarioParams& s = p.scenario;
  s.builtin = ScenarioKind::Custom;
  s.start = Vec2(0.05, 0.3);
  SegmentSpec arc = testing::arc(Vec2(0.0, 0.3), -1.25, 12.5);
  arc.profile = ProfileKind::Cycloidal;
  s.segments = {testing::rest(0.05), testing::line(Vec2(0.1, 0.35), 17.0), arc,
                testing::line(Vec2(0.0, 0.3), 0, 0.125)};
  s.speed_factor = 1.3;
  PlantParams& pl = p.plant;
  pl.type = PlantType::Ideal;
  pl.T_el = 1.1e-3;
  pl.substeps = 3;
  pl.mismatch = {0.1, 1.1, 0.9, 1.2, 0.01, 0.02, 0.003, 0.004};
  p.simulation = {0.1, 2e-4, 2.5};
  return p;
}

TEST(ParamSet, RoundTripIsExact) {
  for (const ParamSet& p : {ParamSet{}, everythingChanged()}) {
    ASSERT_NO_THROW(validate(p));
    const json j = toJson(p);
    const std::string text = j.dump(2);
    const ParamSet q = paramsFromText(text);
    EXPECT_EQ(toJson(q), j);
    EXPECT_EQ(toJson(q).dump(2), text);
    EXPECT_EQ(canonicalText(q), canonicalText(p));
    EXPECT_EQ(paramsHash(q), paramsHash(p));
  }
  // Field by field on the changed set: bit-exact doubles, every string and flag.
  const ParamSet p = everythingChanged();
  const ParamSet q = paramsFromText(toJson(p).dump());
  EXPECT_EQ(q.robot.A[1].x(), 0.1 + 0.2);
  EXPECT_EQ(q.robot.rod[1], 1.0 / 3.0);
  EXPECT_EQ(q.robot.working_mode, p.robot.working_mode);
  EXPECT_EQ(q.robot.assembly_mode, -1);
  ASSERT_EQ(q.robot.masses.size(), 3u);
  EXPECT_EQ(q.robot.masses[1].name, "b");
  EXPECT_EQ(q.robot.masses[1].body, Body::Rod);
  EXPECT_EQ(q.robot.masses[1].leg, 1);
  EXPECT_EQ(q.robot.masses[1].s, 0.25);
  EXPECT_EQ(q.robot.gravity, p.robot.gravity);
  EXPECT_EQ(q.controller.discretization, Discretization::BackwardEuler);
  EXPECT_FALSE(q.controller.velocity_feedforward);
  EXPECT_FALSE(q.controller.acceleration_feedforward);
  EXPECT_EQ(q.anti_windup.mode, AwMode::Backcalc);
  EXPECT_EQ(q.anti_windup.T2, 2.1e-3);
  EXPECT_EQ(q.anti_windup.gamma_rest, GammaRest::Zero);
  EXPECT_EQ(q.anti_windup.k_select, KSelect::Dominant);
  EXPECT_EQ(q.saturation.u_max[1], 30.25);
  EXPECT_EQ(q.saturation.mode, SaturationMode::Torque);
  ASSERT_EQ(q.scenario.segments.size(), 4u);
  EXPECT_EQ(q.scenario.segments[2].type, SegmentType::Arc);
  EXPECT_EQ(q.scenario.segments[2].angle, -1.25);
  EXPECT_EQ(q.scenario.segments[2].profile, ProfileKind::Cycloidal);
  EXPECT_EQ(q.scenario.segments[3].duration, 0.125);
  EXPECT_EQ(q.scenario.speed_factor, 1.3);
  EXPECT_EQ(q.plant.substeps, 3);
  EXPECT_EQ(q.plant.mismatch.coulomb_passive, 0.004);
  EXPECT_EQ(q.simulation.t_end, 2.5);
}

TEST(ParamSet, MissingFieldsKeepTheirDefaults) {
  const ParamSet q = paramsFromText(R"({"controller": {"D": 0.9}})");
  EXPECT_EQ(q.controller.D, 0.9);
  ParamSet d;
  d.controller.D = 0.9;
  EXPECT_EQ(toJson(q), toJson(d));
}

/// The field a bad text is refused for (or "accepted"/"other error" when it is not a ParamError).
std::string refusedField(const std::string& text, std::string* what = nullptr) {
  try {
    paramsFromText(text, "test.json");
  } catch (const ParamError& e) {
    if (what) *what = e.what();
    return e.field();
  } catch (const std::exception& e) {
    if (what) *what = e.what();
    return "other error";
  }
  return "accepted";
}

struct BadCase {
  const char* text;
  const char* field;
};

void expectRefused(const std::vector<BadCase>& cases) {
  for (const BadCase& c : cases) {
    std::string what;
    EXPECT_EQ(refusedField(c.text, &what), c.field) << c.text << "\n  -> " << what;
    EXPECT_NE(what.find(c.field), std::string::npos) << what;  // the message names it too
  }
}

TEST(ParamSet, UnknownFieldsAreRefused) {
  expectRefused({
      {R"({"controler": {}})", "controler"},
      {R"({"controller": {"Tss": 0.00025}})", "controller.Tss"},
      {R"({"plant": {"mismatch": {"payload_kg": 1}}})", "plant.mismatch.payload_kg"},
      {R"({"robot": {"masses": [{"body": "rod", "mass": 1}]}})", "robot.masses[0].mass"},
      {R"({"scenario": {"builtin": "custom", "segments": [{"type": "line", "to": [0.1, 0.3], "peak": 3}]}})",
       "scenario.segments[0].peak"},
  });
}

TEST(ParamSet, NonNumbersWhereNumbersAreExpected) {
  // JSON cannot hold NaN or inf: what comes instead is a string, null, or a number too large.
  expectRefused({
      {R"({"controller": {"D": "0.7"}})", "controller.D"},
      {R"({"controller": {"D": "NaN"}})", "controller.D"},
      {R"({"anti_windup": {"T1": null}})", "anti_windup.T1"},
      {R"({"controller": {"Ts": 1e999}})", "controller.Ts"},
      {R"({"saturation": {"u_max": [25, -1e999]}})", "saturation.u_max[1]"},
      {R"({"scenario": {"builtin": "custom", "segments": [{"type": "rest", "duration": 1e400}]}})",
       "scenario.segments[0].duration"},
      {R"({"robot": {"gravity": [0, null]}})", "robot.gravity"},
  });
  std::string what;
  refusedField("{\n  \"controller\": {\n    \"Ts\": 1e999\n  }\n}", &what);
  EXPECT_NE(what.find("finite"), std::string::npos) << what;
  EXPECT_NE(what.find("line 3"), std::string::npos) << what;
}

TEST(ParamSet, OutOfBoundValuesAreRefused) {
  expectRefused({
      {R"({"anti_windup": {"T1": 0.005, "T2": 0.005}})", "anti_windup.T2"},
      {R"({"anti_windup": {"T1": 0.005, "T2": 0.006}})", "anti_windup.T2"},
      {R"({"anti_windup": {"T2": -0.001}})", "anti_windup.T2"},
      {R"({"controller": {"D": -0.7}})", "controller.D"},
      {R"({"controller": {"T_el": 0.0002, "Ts": 0.00025}})", "controller.Ts"},
      {R"({"robot": {"masses": [{"body": "end_effector", "m": -1}]}})", "robot.masses[0].m"},
      {R"({"robot": {"crank": [0.25, -0.25]}})", "robot.crank[1]"},
      {R"({"robot": {"tau_max": [-20, 20]}})", "robot.tau_max[0]"},
      {R"({"robot": {"I_m": -1e-4}})", "robot.I_m"},
      {R"({"plant": {"mismatch": {"payload": -1}}})", "plant.mismatch.payload"},
      {R"({"plant": {"substeps": 0}})", "plant.substeps"},
      {R"({"saturation": {"u_max": [25, -25]}})", "saturation.u_max[1]"},
      {R"({"simulation": {"t_end": -1}})", "simulation.t_end"},
      {R"({"scenario": {"speed_factor": 0}})", "scenario.speed_factor"},
      {R"({"anti_windup": {"mode": "awcx"}})", "anti_windup.mode"},
      {R"({"plant": {"type": "bulet"}})", "plant.type"},
      {R"({"robot": {"working_mode": [1, 0]}})", "robot.working_mode[1]"},
  });
  // The message says the bound and the value.
  std::string what;
  refusedField(R"({"anti_windup": {"T1": 0.005, "T2": 0.006}})", &what);
  EXPECT_NE(what.find("< anti_windup.T1"), std::string::npos) << what;
  EXPECT_NE(what.find("0.006"), std::string::npos) << what;
}

TEST(ParamSet, WrongTypesAreRefused) {
  expectRefused({
      {R"([1, 2])", "(top level)"},
      {R"({"robot": []})", "robot"},
      {R"({"controller": {"velocity_feedforward": 1}})", "controller.velocity_feedforward"},
      {R"({"plant": {"substeps": 2.5}})", "plant.substeps"},
      {R"({"plant": {"substeps": 4294967297}})", "plant.substeps"},
      {R"({"robot": {"working_mode": [4294967297, -1]}})", "robot.working_mode[0]"},
      {R"({"saturation": {"u_max": 25}})", "saturation.u_max"},
      {R"({"saturation": {"u_max": [25, 25, 25]}})", "saturation.u_max"},
      {R"({"anti_windup": {"mode": 3}})", "anti_windup.mode"},
      {R"({"robot": {"A": [[0, 0]]}})", "robot.A"},
      {R"({"robot": {"masses": [{"body": "wheel"}]}})", "robot.masses[0].body"},
      {R"({"scenario": {"builtin": "custom", "segments": {"type": "rest"}}})", "scenario.segments"},
      {R"({"scenario": {"builtin": "custom", "segments": [{"type": "line"}]}})",
       "scenario.segments[0].to"},
  });
}

TEST(ParamSet, WrongVersionOrFormatIsRefused) {
  expectRefused({
      {R"({"version": 2})", "version"},
      {R"({"version": "1"})", "version"},
      {R"({"version": 1.0})", "version"},
      {R"({"format": "fivebar-scenario"})", "format"},
  });
  std::string what;
  refusedField(R"({"version": 2})", &what);
  EXPECT_NE(what.find("format version 1"), std::string::npos) << what;
  EXPECT_EQ(refusedField(R"({"format": "fivebar-params", "version": 1})"), "accepted");
}

TEST(ParamSet, MalformedJsonNamesLineAndColumn) {
  struct Case {
    std::string text, where;
  };
  const std::vector<Case> cases{
      {"{\n  \"controller\": {\n    \"D\": 0.7,\n  }\n}\n", "line 4, column 3"},  // trailing comma
      {"{\n  \"controller\": {\"D\": 0.7x}\n}", "line 2, column 26"},  // garbage after a number
      {"{\n\n  \"plant\" \"ideal\"\n}",
       "line 3, column 17"},                        // missing colon: at the end of the token
      {"{\"controller\": {", "line 1, column 17"},  // truncated
  };
  for (const Case& c : cases) {
    std::string what;
    EXPECT_EQ(refusedField(c.text, &what), "test.json") << c.text;
    EXPECT_NE(what.find("valid JSON"), std::string::npos) << what;
    EXPECT_NE(what.find(c.where), std::string::npos) << c.text << "\n  -> " << what;
  }
}

/// A fresh empty directory, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "fivebar-control-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  std::vector<std::string> entries() const {
    std::vector<std::string> e;
    for (const auto& d : fs::directory_iterator(path_)) e.push_back(d.path().filename().string());
    std::sort(e.begin(), e.end());
    return e;
  }

 private:
  fs::path path_;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(ParamSet, SaveIsAtomic) {
  TempDir dir;
  const fs::path file = dir.path() / "set.json";
  writeParamsFile(file.string(), ParamSet{});
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"set.json"});  // no temp file left
  EXPECT_EQ(toJson(readParamsFile(file.string())), toJson(ParamSet{}));
  // Overwrite with another set: the new content, still no temp file.
  const ParamSet changed = everythingChanged();
  writeParamsFile(file.string(), changed);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"set.json"});
  EXPECT_EQ(toJson(readParamsFile(file.string())), toJson(changed));
  const std::string before = slurp(file);

  // 1. An invalid set is not written at all.
  ParamSet bad = changed;
  bad.anti_windup.T2 = bad.anti_windup.T1;
  EXPECT_THROW(writeParamsFile(file.string(), bad), ParamError);
  EXPECT_EQ(slurp(file), before);

  // 2. The temp file cannot be created (no file descriptor left, EMFILE; a permission would not
  //    stop root): the old file is intact. Not under the sanitizers: UBSan's vptr check of the
  //    thrown FileError tests memory through a pipe(2), which EMFILE refuses, and then reports a
  //    false "invalid vptr" (the other failures, 1 and 3 here and EFBIG/ENOSPC in
  //    tests/io/atomic_file_test.cpp, run under the sanitizers too).
#if defined(__SANITIZE_ADDRESS__)
  if (false)
#endif
  {
    const int probe = ::open("/dev/null", O_RDONLY);
    ASSERT_GE(probe, 0);
    ::close(probe);
    rlimit oldFiles{};
    ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &oldFiles), 0);
    rlimit none = oldFiles;
    none.rlim_cur = static_cast<rlim_t>(probe);  // the next open fails
    ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &none), 0);
    bool failed = false;
    try {
      writeParamsFile(file.string(), ParamSet{});
    } catch (const Error&) {
      failed = true;
    }
    ::setrlimit(RLIMIT_NOFILE, &oldFiles);
    EXPECT_TRUE(failed);
    EXPECT_EQ(slurp(file), before);
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"set.json"});
  }

  // 3. The write fails halfway (file size limit, EFBIG): the old file is intact and the partial
  //    temp file is removed.
  const auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit oldLimit{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &oldLimit), 0);
  rlimit small = oldLimit;
  small.rlim_cur = 64;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    writeParamsFile(file.string(), ParamSet{});
  } catch (const Error&) {
    threw = true;
  }
  ::setrlimit(RLIMIT_FSIZE, &oldLimit);
  std::signal(SIGXFSZ, oldHandler);
  EXPECT_TRUE(threw);
  EXPECT_EQ(slurp(file), before);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"set.json"});

  // 4. A missing directory: nothing is created.
  EXPECT_THROW(writeParamsFile((dir.path() / "missing" / "x.json").string(), ParamSet{}), Error);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"set.json"});
}

TEST(ParamSet, ReadErrorsNameTheFile) {
  TempDir dir;
  const fs::path file = dir.path() / "broken.json";
  std::ofstream(file) << "{\n  \"controller\": {\n    \"D\": 0.7,\n  }\n}\n";
  try {
    readParamsFile(file.string());
    ADD_FAILURE() << "accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), file.string());
    EXPECT_NE(std::string(e.what()).find("line 4, column 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readParamsFile((dir.path() / "none.json").string()), ParamError);
}

TEST(ParamSet, ScenarioFilesReadAndNameTheirErrors) {
  TempDir dir;
  ScenarioParams s;
  s.start = Vec2(0.05, 0.3);
  s.segments = {testing::line(Vec2(0.1, 0.35), 17.0), testing::arc(Vec2(0.0, 0.3), -1.0, 10.0),
                testing::rest(0.1)};
  s.speed_factor = 1.5;
  const fs::path file = dir.path() / "s.json";
  writeFileAtomic(file.string(), scenarioToJson(s).dump(2));
  const ScenarioParams r = readScenarioFile(file.string());
  EXPECT_EQ(r.builtin, ScenarioKind::Custom);
  EXPECT_EQ(scenarioToJson(r), scenarioToJson(s));
  // A bad segment is named with the file.
  json j = scenarioToJson(s);
  j["segments"][1]["angle"] = "wide";
  writeFileAtomic(file.string(), j.dump());
  try {
    readScenarioFile(file.string());
    ADD_FAILURE() << "accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), file.string() + ": segments[1].angle");
  }
  j = scenarioToJson(s);
  j["version"] = 3;
  writeFileAtomic(file.string(), j.dump());
  EXPECT_THROW(readScenarioFile(file.string()), ParamError);
}

// ---- the shipped examples and the field reference -------------------------------------------

const fs::path kSource = FIVEBAR_SOURCE_DIR;

TEST(ParamSet, ShippedDefaultSetIsTheDefaults) {
  const ParamSet p = readParamsFile((kSource / "resources/params/default.json").string());
  EXPECT_EQ(toJson(p), toJson(ParamSet{}));
}

TEST(ParamSet, ShippedArcScenarioPassesTheWorkspaceCheck) {
  const std::string path = (kSource / "resources/scenarios/arc-demo.json").string();
  const ScenarioParams s = readScenarioFile(path);
  bool line = false, arc = false;
  for (const auto& g : s.segments) {
    line |= g.type == SegmentType::Line;
    arc |= g.type == SegmentType::Arc;
  }
  EXPECT_TRUE(line && arc);
  ParamSet p;
  p.scenario.file = path;
  resolveScenarioFile(p);  // as the CLI and the studio do before a run
  const RunResult r =
      simulate(p, AwMode::Awca, PlantType::Ideal);  // checks the workspace, then runs
  EXPECT_FALSE(r.metrics.diverged) << r.metrics.reason;
}

void leafPaths(const json& j, const std::string& prefix, std::set<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      leafPaths(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else if (j.is_array() && !j.empty() && j[0].is_object()) {
    for (const json& e : j) leafPaths(e, prefix + "[]", out);
  } else {
    out.insert(prefix);
  }
}

TEST(ParamSet, ReferenceDocumentsEveryField) {
  // docs/parameters.md names every field of the format as `path` (arrays of objects as
  // `path[].field`).
  const std::string doc = slurp(kSource / "docs/parameters.md");
  ASSERT_FALSE(doc.empty());
  std::set<std::string> fields;
  ParamSet p = everythingChanged();
  p.scenario.file = "x.json";
  leafPaths(toJson(p), "", fields);
  ASSERT_GT(fields.size(), 40u);
  for (const std::string& f : fields) EXPECT_NE(doc.find("`" + f + "`"), std::string::npos) << f;
}

TEST(ParamSet, ReferenceExamplesAreValid) {
  // Every ```json block of docs/parameters.md is a valid parameter set or scenario file.
  const std::string doc = slurp(kSource / "docs/parameters.md");
  TempDir dir;
  int sets = 0, scenarios = 0;
  for (size_t pos = 0; (pos = doc.find("```json\n", pos)) != std::string::npos;) {
    const size_t begin = pos + 8, end = doc.find("```", begin);
    ASSERT_NE(end, std::string::npos);
    const std::string text = doc.substr(begin, end - begin);
    pos = end + 3;
    const json j = json::parse(text);
    if (j.at("format") == "fivebar-params") {
      const ParamSet p = paramsFromText(text, "example");
      EXPECT_NO_THROW(Simulation(p, AwMode::Awcs, PlantType::Ideal))
          << text;  // the scenario passes the checks
      ++sets;
    } else {
      const fs::path f = dir.path() / "example.json";
      writeFileAtomic(f.string(), text);
      EXPECT_NO_THROW(readScenarioFile(f.string())) << text;
      ++scenarios;
    }
  }
  EXPECT_GE(sets, 1);
  EXPECT_GE(scenarios, 1);
}

}  // namespace
}  // namespace fivebar
