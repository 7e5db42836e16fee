// Export formats (issue 7): json and yaml round trips, metadata, validation on import.
#include "core/io/export.hpp"

#include <cmath>
#include <regex>

#include <gtest/gtest.h>

#include "core/common/error.hpp"
#include "core/params/param_json.hpp"

namespace fivebar {
namespace {

using nlohmann::json;

/// A set that differs from the defaults everywhere the formats have to carry something:
/// a custom scenario with every segment type, strings that need escaping, odd numbers.
ParamSet richSet() {
  ParamSet p;
  p.robot.masses[6].name = "tool \"A\"\\ \xC3\xA9\t\n\x01 #1";
  p.robot.masses[2].m = 0.1 + 0.2;  // 0.30000000000000004: needs 17 digits
  p.robot.gravity = Vec2(0.0, -9.81);
  p.robot.tau_max = {18.5, 21.0};
  p.controller.D = 0.9;
  p.controller.Ts = 1e-4;
  p.controller.velocity_feedforward = false;
  p.anti_windup.mode = AwMode::Awcs;
  p.anti_windup.T1 = 6.5e-3;
  p.anti_windup.T2 = 1.3e-3;
  p.anti_windup.gamma_rest = GammaRest::Zero;
  p.anti_windup.k_select = KSelect::Dominant;
  p.anti_windup.gamma_max = 7.25;
  p.saturation.u_max = {22.5, 30.0};
  p.saturation.mode = SaturationMode::Torque;
  p.scenario.builtin = ScenarioKind::Custom;
  p.scenario.start = Vec2(0.05, 0.3);
  SegmentSpec line;
  line.type = SegmentType::Line;
  line.to = Vec2(0.15, 0.35);
  line.peak_accel = 12;
  SegmentSpec rest;
  rest.type = SegmentType::Rest;
  rest.duration = 0.2;
  SegmentSpec arc;
  arc.type = SegmentType::Arc;
  arc.center = Vec2(0.1, 0.35);
  arc.angle = -1.25;
  arc.duration = 0.4;
  arc.profile = ProfileKind::Cycloidal;
  p.scenario.segments = {line, rest, arc, rest};
  p.scenario.speed_factor = 1.1;
  p.plant.type = PlantType::Ideal;
  p.plant.substeps = 4;
  p.plant.mismatch.payload = 0.05;
  p.simulation.t_end = 2.5;
  return p;
}

TEST(Export, FormatsAndBadFormatNames) {
  EXPECT_EQ(exportFormats(), (std::vector<std::string>{"json", "c", "octave", "yaml"}));
  for (const std::string bad : {"xml", "JSON", "", "yml"}) {
    try {
      exportParams(ParamSet{}, bad);
      ADD_FAILURE() << "accepted format " << bad;
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), "format");
      EXPECT_EQ(e.value(), "\"" + bad + "\"");
    }
  }
  try {
    importParams("{}", "c");
    ADD_FAILURE() << "import accepted format c";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "format");
  }
}

TEST(Export, RejectsAnInvalidSetNamingTheField) {
  ParamSet p;
  p.anti_windup.T2 = p.anti_windup.T1;
  for (const auto& f : exportFormats()) {
    try {
      exportParams(p, f);
      ADD_FAILURE() << f << " exported T2 = T1";
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), "anti_windup.T2") << f;
    }
  }
}

TEST(Export, ExactLiteral) {
  EXPECT_EQ(exactLiteral(25), "25.0");
  EXPECT_EQ(exactLiteral(1e-5), "1.0e-05");
  EXPECT_EQ(exactLiteral(0.00025), "0.00025");
  EXPECT_EQ(exactLiteral(-2.5), "-2.5");
  EXPECT_EQ(exactLiteral(0.0), "0.0");
  for (double v :
       {0.1 + 0.2, 1.0 / 3.0, -6.02214076e23, 5e-324, 1.7976931348623157e308, 625.0 / 7}) {
    const std::string s = exactLiteral(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
    EXPECT_NE(s.find_first_of(".e"), std::string::npos) << s;
  }
}

TEST(Export, MetadataCarriesVersionUnitsHashAndDesign) {
  const ParamSet p = richSet();
  const json m = exportMetadata(p);
  EXPECT_EQ(m.at("format"), "fivebar-export");
  EXPECT_EQ(m.at("version"), kExportFormatVersion);
  EXPECT_EQ(m.at("params_hash"), paramsHash(p));
  EXPECT_EQ(m.at("units").at("controller.Ts"), "s");
  EXPECT_EQ(m.at("units").at("saturation.u_max"), "m/s^2");
  EXPECT_EQ(m.at("units").at("export.design.K_A.b"), "s");
  const ExportDesign d = exportDesign(p);
  // eq. (12)
  const CascadeDesign c = CascadeDesign::fromDamping(0.9, p.controller.T_el);
  EXPECT_EQ(m.at("design").at("V1").get<double>(), c.V1);
  EXPECT_EQ(m.at("design").at("T_I").get<double>(), c.T_I);
  EXPECT_EQ(m.at("design").at("T_L").get<double>(), c.T_L);
  EXPECT_EQ(m.at("design").at("K_A").at("b").get<std::vector<double>>(), d.ka.b);
  EXPECT_EQ(d.ka.b.size(), 4u);
  EXPECT_EQ(d.kvel.b.size(), 2u);
  // The discrete K_A matches the continuous one at s = (2/Ts)(1 - z^-1)/(1 + z^-1) (Tustin).
  for (double w : {1.0, 100.0, 3000.0, 20000.0}) {
    const cplx z = std::polar(1.0, w * p.controller.Ts);
    const cplx s = (2.0 / p.controller.Ts) * (z - 1.0) / (z + 1.0);
    EXPECT_LT(std::abs(d.ka(z) - d.axis.KA()(s)) / std::abs(d.axis.KA()(s)), 1e-10) << w;
  }
  // l0: the direct feedthrough of the discrete algebraic loop, in (0, 1) like its continuous
  // counterpart L_v(inf) = 1 - T2/T1 (eq. 14), so the loop has one solution every sample.
  const double g = d.kvel.b[0] * d.ka.b[0];
  EXPECT_EQ(d.l0, g / (1 + g));
  EXPECT_GT(d.l0, 0.0);
  EXPECT_LT(d.l0, 1.0);
  EXPECT_EQ(m.at("design").at("L_v_inf").get<double>(), 1 - p.anti_windup.T2 / p.anti_windup.T1);
}

TEST(Export, JsonIsTheParameterFilePlusAnExportKey) {
  const ParamSet p = richSet();
  const json j = json::parse(exportParams(p, "json"));
  json plain = j;
  plain.erase("export");
  EXPECT_EQ(plain, toJson(p));
  EXPECT_EQ(j.at("export"), exportMetadata(p));
}

TEST(Export, JsonAndYamlRoundTripExactly) {
  for (const ParamSet& p : {ParamSet{}, richSet()}) {
    for (const std::string f : {"json", "yaml"}) {
      const std::string text = exportParams(p, f);
      const ParamSet q = importParams(text, f);
      EXPECT_EQ(canonicalText(q), canonicalText(p)) << f;
      EXPECT_EQ(paramsHash(q), paramsHash(p)) << f;
      EXPECT_EQ(exportParams(q, f), text)
          << f << ": export -> import -> export is not a fixed point";
    }
  }
}

TEST(Export, YamlIsARos2ParameterFile) {
  const ParamSet p = richSet();
  const std::string y = exportParams(p, "yaml");
  EXPECT_EQ(y.find("fivebar_controller:\n  ros__parameters:\n"), y.find("fivebar_controller:"));
  EXPECT_NE(y.find("# FIVEBAR Anti-Windup Studio"), std::string::npos);
  EXPECT_NE(y.find(paramsHash(p)), std::string::npos);
  // Doubles always carry a '.', so that ROS 2 types them as doubles; integers stay integers.
  EXPECT_NE(y.find("      u_max: [22.5, 30.0]  # m/s^2\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\n      Ts: 1.0e-04  # s\n"), std::string::npos) << y;
  EXPECT_NE(y.find("      working_mode: [1, -1]\n"), std::string::npos);
  EXPECT_NE(y.find("      substeps: 4\n"), std::string::npos);
  // Nested arrays are flattened into parallel arrays.
  EXPECT_NE(y.find("        leg: [0, 1, 0, 0, 1, 1, 0]\n"), std::string::npos) << y;
  EXPECT_NE(y.find("        type: [\"line\", \"rest\", \"arc\", \"rest\"]\n"), std::string::npos);
  EXPECT_NE(y.find("        x: [-0.1, 0.1]  # m\n"), std::string::npos);
  // No nested sequence anywhere, no empty one (ROS 2 cannot type it).
  EXPECT_EQ(y.find("[["), std::string::npos);
  EXPECT_EQ(y.find("[]"), std::string::npos);
  // The tree maps back to the studio's exactly (ints stay ints, doubles doubles).
  json tree = toJson(p);
  tree["export"] = exportMetadata(p);
  EXPECT_EQ(treeFromYaml(y), tree);
}

TEST(Export, YamlReaderAcceptsWhatTheSubsetAllows) {
  const std::string y =
      "# a hand-written file\n"
      "/**:\n"
      "    ros__parameters:   # any indentation, the same within one map\n"
      "      controller:\n"
      "         Ts: 2.0e-4\n"
      "         D: 1   # an integer is a number too\n"
      "         discretization: \"backward_euler\"\n"
      "\n"
      "      anti_windup: \n"
      "         mode: \"awcs\"  # comment after a string with a # \"inside\"\n"
      "         T2: .002\n"
      "      robot:\n"
      "        masses:\n"
      "          name: [\"a #1\", \"b, c\"]\n"
      "          body: [\"crank\", \"end_effector\"]\n"
      "          leg: [ 0 , 1 ]\n"
      "          s: [1.0, 1.0]\n"
      "          m: [0.2, 0.3]\n"
      "      scenario:\n"
      "        builtin: \"custom\"\n"
      "        segments:\n"
      "          type: [\"line\", \"rest\"]\n"
      "          to_x: [0.15, 0.0]\n"
      "          to_y: [0.3, 0.0]\n"
      "          duration: [0.5, 0.25]\n";
  const ParamSet p = importParams(y, "yaml");
  EXPECT_EQ(p.controller.Ts, 2e-4);
  EXPECT_EQ(p.controller.D, 1.0);
  EXPECT_EQ(p.controller.discretization, Discretization::BackwardEuler);
  EXPECT_EQ(p.anti_windup.mode, AwMode::Awcs);
  EXPECT_EQ(p.anti_windup.T2, 0.002);
  ASSERT_EQ(p.robot.masses.size(), 2u);
  EXPECT_EQ(p.robot.masses[0].name, "a #1");
  EXPECT_EQ(p.robot.masses[1].name, "b, c");
  EXPECT_EQ(p.robot.masses[1].body, Body::EndEffector);
  EXPECT_EQ(p.robot.masses[1].m, 0.3);
  ASSERT_EQ(p.scenario.segments.size(), 2u);
  EXPECT_EQ(p.scenario.segments[0].to, Vec2(0.15, 0.3));
  EXPECT_EQ(p.scenario.segments[1].type, SegmentType::Rest);
  EXPECT_EQ(p.scenario.segments[1].duration, 0.25);
}

/// The ParamError of importing `text` (fails the test when none is thrown).
ParamError importError(const std::string& text, const std::string& format) {
  try {
    importParams(text, format);
  } catch (const ParamError& e) {
    return e;
  }
  ADD_FAILURE() << "imported without error:\n" << text;
  return ParamError("", "", "");
}

std::string replaceOnce(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "no \"" << from << "\" in the export";
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(Export, BadYamlNamesTheField) {
  const std::string y = exportParams(ParamSet{}, "yaml");
  const std::string ts = "      Ts: 0.00025  # s\n";
  const std::string t2 = "      T2: 0.00175  # s\n";
  // NaN, infinity, T2 >= T1, unknown fields, wrong types: the parameter set's field named.
  EXPECT_EQ(importError(replaceOnce(y, ts, "      Ts: .nan\n"), "yaml").field(), "controller.Ts");
  EXPECT_EQ(importError(replaceOnce(y, ts, "      Ts: .nan\n"), "yaml").bound(), "a finite number");
  EXPECT_EQ(importError(replaceOnce(y, ts, "      Ts: -.inf\n"), "yaml").field(), "controller.Ts");
  EXPECT_EQ(importError(replaceOnce(y, ts, "      Ts: 1e999\n"), "yaml").field(), "controller.Ts");
  EXPECT_EQ(importError(replaceOnce(y, ts, "      Ts: fast\n"), "yaml").field(), "controller.Ts");
  EXPECT_EQ(importError(replaceOnce(y, ts, "      Ts: \"0.00025\"\n"), "yaml").field(),
            "controller.Ts");
  const ParamError e = importError(replaceOnce(y, t2, "      T2: 0.007\n"), "yaml");
  EXPECT_EQ(e.field(), "anti_windup.T2");
  EXPECT_NE(std::string(e.what()).find("T2 < T1"), std::string::npos) << e.what();
  EXPECT_EQ(importError(replaceOnce(y, ts, ts + "      Tss: 0.1\n"), "yaml").field(),
            "controller.Tss");
  EXPECT_EQ(importError(replaceOnce(y, ts, ts + "      Ts: 0.1\n"), "yaml").field(),
            "controller.Ts");
  EXPECT_EQ(importError(replaceOnce(y, "        leg: [0, 1, 0, 0, 1, 1, 0]", "        leg: [0, 1]"),
                        "yaml")
                .field(),
            "robot.masses.leg");
  EXPECT_EQ(importError(replaceOnce(y, "        leg: [0, 1, 0, 0, 1, 1, 0]",
                                    "        leg: [0, 1, 0, 0, 1, 1, 2]"),
                        "yaml")
                .field(),
            "robot.masses[6].leg");
  EXPECT_EQ(importError(replaceOnce(y, "        leg: [0, 1, 0, 0, 1, 1, 0]",
                                    "        leg: [0, 1, 0, 0, 1, 1, [0]]"),
                        "yaml")
                .field(),
            "robot.masses.leg[6]");
  EXPECT_EQ(importError(replaceOnce(y, "        leg: [0, 1, 0, 0, 1, 1, 0]",
                                    "        leg: [0, 1, 0, 0, 1, 1, 0"),
                        "yaml")
                .field(),
            "robot.masses.leg");
  // Structure: tabs, bad indentation, no ros__parameters, a second node.
  EXPECT_EQ(
      importError(replaceOnce(y, ts, "\tTs: 0.00025\n"), "yaml").field().rfind("yaml line ", 0),
      0u);
  EXPECT_EQ(importError(replaceOnce(y, ts, "       Ts: 0.00025\n"), "yaml")
                .field()
                .rfind("yaml line ", 0),
            0u);
  EXPECT_EQ(importError(replaceOnce(y, "  ros__parameters:", "  parameters:"), "yaml")
                .field()
                .rfind("yaml line ", 0),
            0u);
  EXPECT_EQ(importError(y + "other_node:\n  ros__parameters:\n    a: 1\n", "yaml")
                .field()
                .rfind("yaml line ", 0),
            0u);
  EXPECT_EQ(importError("", "yaml").field(), "yaml");
  // Edited after the export: the hash no longer belongs to the parameters.
  const std::string d = "      D: 0.7071067811865476  # 1\n";
  EXPECT_EQ(importError(replaceOnce(y, d, "      D: 0.75  # 1\n"), "yaml").field(),
            "export.params_hash");
  EXPECT_EQ(importError(replaceOnce(y, "\n    version: 1\n", "\n    version: 2\n"), "yaml").field(),
            "version");
}

TEST(Export, YamlWithoutTheExportBlockImportsEditedValues) {
  const std::string y = exportParams(ParamSet{}, "yaml");
  // Cut the export block (it runs from "    export:" to the next key at the same depth).
  const auto b = y.find("    export:\n");
  ASSERT_NE(b, std::string::npos);
  auto e = y.find("\n    f", b);  // "    format:" follows "export" in key order
  ASSERT_NE(e, std::string::npos);
  std::string edited = y.substr(0, b) + y.substr(e + 1);
  edited = replaceOnce(edited, "      D: 0.7071067811865476  # 1\n", "      D: 0.75  # 1\n");
  EXPECT_EQ(importParams(edited, "yaml").controller.D, 0.75);
}

TEST(Export, BadJsonNamesTheField) {
  const ParamSet p;
  const json good = json::parse(exportParams(p, "json"));
  const auto err = [](const json& j) { return importError(j.dump(), "json"); };
  json j = good;
  j["controller"]["Ts"] = "fast";
  EXPECT_EQ(err(j).field(), "controller.Ts");
  j = good;
  j["anti_windup"]["T2"] = 0.01;
  EXPECT_EQ(err(j).field(), "anti_windup.T2");
  j = good;
  j["controller"]["bogus"] = 1;
  EXPECT_EQ(err(j).field(), "controller.bogus");
  j = good;
  j["export"]["version"] = 99;
  EXPECT_EQ(err(j).field(), "export.version");
  j = good;
  j["export"]["format"] = "other";
  EXPECT_EQ(err(j).field(), "export.format");
  j = good;
  j["export"]["params_hash"] = "00";
  EXPECT_EQ(err(j).field(), "export.params_hash");
  j = good;
  j["export"].erase("params_hash");
  EXPECT_EQ(err(j).field(), "export.params_hash");
  j = good;
  j["export"]["design"]["K_A"]["b"][2] = j["export"]["design"]["K_A"]["b"][2].get<double>() * 1.001;
  EXPECT_EQ(err(j).field(), "export.design.K_A.b[2]");
  j = good;
  j["export"]["design"]["extra"] = 1;
  EXPECT_EQ(err(j).field(), "export.design.extra");
  j = good;
  j["export"]["units"]["controller.Ts"] = "ms";
  EXPECT_EQ(err(j).field(), "export.units.controller.Ts");
  // NaN cannot be written in JSON: the text is a syntax error, named with its line.
  std::string t = exportParams(p, "json");
  t = replaceOnce(t, "\"Ts\": 0.00025", "\"Ts\": NaN");
  const ParamError s = importError(t, "json");
  EXPECT_EQ(s.field(), "json");
  EXPECT_NE(s.value().find("line "), std::string::npos);
  // A number beyond a double is not infinity either.
  const ParamError big =
      importError(replaceOnce(exportParams(p, "json"), "\"Ts\": 0.00025", "\"Ts\": 1e999"), "json");
  EXPECT_TRUE(big.field() == "controller.Ts" || big.field() == "json") << big.what();
  // A plain parameter file (no export key) imports too.
  EXPECT_EQ(canonicalText(importParams(toJson(p).dump(), "json")), canonicalText(p));
}

}  // namespace
}  // namespace fivebar
