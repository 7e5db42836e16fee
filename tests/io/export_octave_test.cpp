// The octave export: the script's literals are the core's coefficients; where Octave (with the
// control package) is installed, the script runs and its own checks pass.
#include <cstdlib>
#include <iostream>
#include <map>
#include <regex>

#include <gtest/gtest.h>

#include "core/io/export.hpp"
#include "core/params/param_json.hpp"
#include "tests/io/export_helpers.hpp"

namespace fivebar {
namespace {

namespace fs = std::filesystem;
using test::quote;
using test::shell;

/// name -> numbers of every "name = number;" and "name = [n, n, ...];" line.
std::map<std::string, std::vector<double>> literals(const std::string& script) {
  std::map<std::string, std::vector<double>> m;
  const std::regex line(R"(^([A-Za-z_][A-Za-z0-9_]*) = (\[[^\]]*\]|[-+0-9.eE]+);)");
  std::istringstream in(script);
  for (std::string l; std::getline(in, l);) {
    std::smatch s;
    if (!std::regex_search(l, s, line)) continue;
    std::string v = s[2];
    if (v.front() == '[') v = v.substr(1, v.size() - 2);
    std::vector<double> nums;
    std::istringstream vs(v);
    for (std::string tok; std::getline(vs, tok, ',');) nums.push_back(std::stod(tok));
    m[s[1]] = nums;
  }
  return m;
}

ParamSet tunedSet(const std::string& disc) {
  ParamSet p;
  p.controller.D = 0.85;
  p.controller.discretization = parseEnum<Discretization>(disc, "controller.discretization");
  p.anti_windup.T1 = 6e-3;
  p.anti_windup.T2 = 1.2e-3;
  p.saturation.u_max = {24.0, 26.5};
  return p;
}

TEST(ExportOctave, ScriptHoldsTheCoresCoefficients) {
  for (const std::string disc : {"tustin", "backward_euler"}) {
    const ParamSet p = tunedSet(disc);
    const std::string m = exportParams(p, "octave");
    const ExportDesign d = exportDesign(p);
    const auto lit = literals(m);
    const std::map<std::string, std::vector<double>> expect{
        {"D", {0.85}},
        {"T_el", {p.controller.T_el}},
        {"Ts", {p.controller.Ts}},
        {"V1", {d.axis.c.V1}},
        {"T_I", {d.axis.c.T_I}},
        {"V2", {d.axis.c.V2}},
        {"T_R", {d.axis.c.T_R}},
        {"T_L", {d.axis.c.T_L}},
        {"T1", {6e-3}},
        {"T2", {1.2e-3}},
        {"u_max", {24.0, 26.5}},
        {"gamma_max", {p.anti_windup.gamma_max}},
        {"K_vel_b", d.kvel.b},
        {"K_vel_a", d.kvel.a},
        {"K_pos_b", d.kpos.b},
        {"K_pos_a", d.kpos.a},
        {"K_A_b", d.ka.b},
        {"K_A_a", d.ka.a},
        {"l0", {d.l0}},
        {"fivebar_export_format_version", {static_cast<double>(kExportFormatVersion)}},
    };
    for (const auto& [name, values] : expect) {
      ASSERT_TRUE(lit.count(name)) << disc << ": no literal " << name;
      EXPECT_EQ(lit.at(name), values) << disc << ": " << name;  // bit for bit
    }
    EXPECT_EQ(d.ka.b.size(), 4u);
    EXPECT_NE(m.find("fivebar_params_hash = '" + paramsHash(p) + "';"), std::string::npos);
    EXPECT_NE(m.find("discretization = '" + disc + "';"), std::string::npos);
    EXPECT_NE(m.find("pkg load control"), std::string::npos);
    EXPECT_NE(m.find("s = tf('s');"), std::string::npos);
    EXPECT_NE(m.find("c2d(K_A, Ts, 'tustin')"), std::string::npos);
    EXPECT_NE(m.find("nyquist(-L_v_lin, w)"), std::string::npos);
    EXPECT_NE(m.find("nyquist(-L_v_aw, w)"), std::string::npos);
    EXPECT_NE(m.find("minus_inv_N = -1 ./ N;"), std::string::npos);
  }
}

TEST(ExportOctave, ScriptRunsInOctave) {
  // CI installs Octave and sets FIVEBAR_REQUIRE_OCTAVE=1: there a missing Octave fails the test.
  const bool required = std::getenv("FIVEBAR_REQUIRE_OCTAVE") != nullptr;
  if (!test::haveCommand("octave")) {
    if (required) FAIL() << "FIVEBAR_REQUIRE_OCTAVE is set but Octave is not installed";
    std::cout << "[ octave export ] Octave is not installed: checked the script's text only "
                 "(ExportOctave.ScriptHoldsTheCoresCoefficients)\n";
    GTEST_SKIP()
        << "Octave is not installed (apt-get install octave octave-control): checked the text only";
  }
  const fs::path root = test::scratchDir();
  if (shell("octave --no-gui -q --no-history --eval \"pkg load control\" > " +
            quote(root / "pkg.log") + " 2>&1") != 0) {
    if (required)
      FAIL() << "FIVEBAR_REQUIRE_OCTAVE is set but Octave has no control package\n"
             << test::readText(root / "pkg.log");
    GTEST_SKIP()
        << "Octave has no control package (apt-get install octave-control): checked the text only\n"
        << test::readText(root / "pkg.log");
  }
  for (const std::string disc : {"tustin", "backward_euler"}) {
    const fs::path dir = root / disc;
    fs::create_directories(dir);
    test::writeText(dir / "fivebar_params.m", exportParams(tunedSet(disc), "octave"));
    // Without a display there is no graphics toolkit: the script computes the loci, skips the plot.
    const std::string run =
        "cd " + quote(dir) +
        " && env -u DISPLAY octave --no-gui -q --no-history fivebar_params.m > run.log 2>&1";
    const int rc = shell(run);
    const std::string log = test::readText(dir / "run.log");
    EXPECT_EQ(rc, 0) << disc << ":\n" << log;
    EXPECT_NE(log.find("fivebar: the coefficients agree"), std::string::npos) << log;
    EXPECT_NE(log.find("K_A    literal coefficients vs K(s(z))"), std::string::npos) << log;
    if (disc == "tustin") {
      EXPECT_NE(log.find("K_A    c2d('tustin') vs literal"), std::string::npos) << log;
    }
    std::cout << "[ octave export ] " << disc << ":\n" << log;
  }
  // The plot, under a virtual display where there is one.
  if (!test::haveCommand("xvfb-run")) {
    std::cout << "[ octave export ] no xvfb-run: the Nyquist plot was not drawn\n";
    return;
  }
  const fs::path dir = root / "tustin";
  const std::string run = "cd " + quote(dir) +
                          " && FIVEBAR_PLOT_FILE=loci.png xvfb-run -a octave --no-gui -q "
                          "--no-history fivebar_params.m > plot.log 2>&1";
  const int rc = shell(run);
  const std::string log = test::readText(dir / "plot.log");
  if (rc != 0 && log.find("ft_text_renderer") != std::string::npos) {
    std::cout << "[ octave export ] Octave found no font to draw with (apt-get install "
                 "fonts-freefont-otf): "
                 "the Nyquist plot was not drawn\n";
    return;
  }
  EXPECT_EQ(rc, 0) << log;
  EXPECT_GT(fs::exists(dir / "loci.png") ? fs::file_size(dir / "loci.png") : 0u, 1000u) << log;
}

}  // namespace
}  // namespace fivebar
