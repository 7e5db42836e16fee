// fivebar export / import on the command line: files written, exit codes 0 / 2 / 1.
#include <gtest/gtest.h>

#include "core/io/export.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"
#include "tests/io/export_helpers.hpp"

namespace fivebar {
namespace {

namespace fs = std::filesystem;
using test::quote;
using test::shell;

fs::path cliPath() {
  return fs::path(FIVEBAR_BINARY_DIR) / "app" / "cli" / "fivebar";
}

class ExportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(cliPath()))
      GTEST_SKIP() << "the fivebar program is not built (" << cliPath()
                   << "): build the target fivebar";
    dir_ = test::scratchDir();
  }
  int run(const std::string& args) {
    return shell(quote(cliPath()) + " " + args + " > " + quote(dir_ / "stdout") + " 2> " +
                 quote(dir_ / "stderr"));
  }
  std::string err() const { return test::readText(dir_ / "stderr"); }
  fs::path dir_;
};

TEST_F(ExportCli, ExportsEveryFormatAtomically) {
  ParamSet p;
  p.anti_windup.mode = AwMode::Awcs;
  p.anti_windup.T2 = 2e-3;
  writeParamsFile((dir_ / "p.json").string(), p);
  for (const auto& f : exportFormats()) {
    const fs::path out = dir_ / ("out." + f);
    ASSERT_EQ(run("export --params " + quote(dir_ / "p.json") + " --format " + f + " --out " +
                  quote(out)),
              0)
        << err();
    EXPECT_EQ(test::readText(out), exportParams(p, f)) << f;
  }
  // No --params: the defaults.
  ASSERT_EQ(run("export --format json --out " + quote(dir_ / "d.json")), 0) << err();
  EXPECT_EQ(test::readText(dir_ / "d.json"), exportParams(ParamSet{}, "json"));
  // No temporary file left behind.
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(ExportCli, ImportsYamlAndJsonBack) {
  ParamSet p;
  p.controller.D = 0.8;
  p.saturation.u_max = {20.0, 30.0};
  test::writeText(dir_ / "p.yaml", exportParams(p, "yaml"));
  ASSERT_EQ(run("import --format yaml --in " + quote(dir_ / "p.yaml") + " --out " +
                quote(dir_ / "p.json")),
            0)
      << err();
  EXPECT_EQ(paramsHash(readParamsFile((dir_ / "p.json").string())), paramsHash(p));
  test::writeText(dir_ / "e.json", exportParams(p, "json"));
  ASSERT_EQ(run("import --format json --in " + quote(dir_ / "e.json") + " --out " +
                quote(dir_ / "q.json")),
            0)
      << err();
  EXPECT_EQ(test::readText(dir_ / "q.json"), test::readText(dir_ / "p.json"));
}

TEST_F(ExportCli, BadInputExitsTwoAndFailureOne) {
  EXPECT_EQ(run("export --format xml --out " + quote(dir_ / "x")), 2);
  EXPECT_NE(err().find("format"), std::string::npos) << err();
  EXPECT_FALSE(fs::exists(dir_ / "x"));
  EXPECT_EQ(run("export --params " + quote(dir_ / "missing.json") + " --format c --out " +
                quote(dir_ / "x")),
            2);
  test::writeText(dir_ / "bad.json", "{\"anti_windup\": {\"T2\": 0.5}}");
  EXPECT_EQ(
      run("export --params " + quote(dir_ / "bad.json") + " --format c --out " + quote(dir_ / "x")),
      2);
  EXPECT_NE(err().find("anti_windup.T2"), std::string::npos) << err();
  test::writeText(dir_ / "bad.yaml",
                  "fivebar_controller:\n  ros__parameters:\n    controller:\n      Ts: .nan\n");
  EXPECT_EQ(
      run("import --format yaml --in " + quote(dir_ / "bad.yaml") + " --out " + quote(dir_ / "x")),
      2);
  EXPECT_NE(err().find("controller.Ts"), std::string::npos) << err();
  EXPECT_EQ(run("export --out " + quote(dir_ / "x")), 2) << "--format is required";
  // A directory that does not exist: the write fails.
  EXPECT_EQ(run("export --format yaml --out " + quote(dir_ / "no" / "such" / "dir.yaml")), 1)
      << err();
}

}  // namespace
}  // namespace fivebar
