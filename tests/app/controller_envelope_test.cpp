// The controller's envelope as pure functions (app/controller/envelope.hpp): the fixed rules
// against the controller's own set, the ranges, scenario.file, and checkUpload listing every
// violation (engine and envelope) with texts the link can carry.

#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/controller/envelope.hpp"
#include "core/common/utf8.hpp"
#include "core/link/params_messages.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::controller {
namespace {

ParamSet own() {
  ParamSet p;
  p.controller.Ts = 0.00025;
  return p;
}

std::vector<std::string> fields(const std::vector<link::ParamViolation>& v) {
  std::vector<std::string> f;
  for (const auto& x : v) f.push_back(x.field);
  return f;
}

std::vector<link::ParamViolation> upload(const std::function<void(nlohmann::json&)>& edit,
                                         const EnvelopeConfig& cfg = EnvelopeConfig::builtin()) {
  nlohmann::json j = toJson(own());
  edit(j);
  ParamSet accepted;
  return checkUpload(j.dump(), own(), cfg, accepted);
}

TEST(ControllerEnvelope, OwnSetIsInside) {
  EXPECT_TRUE(checkEnvelope(own(), own(), EnvelopeConfig::builtin()).empty());
  ParamSet accepted;
  const ParamSet o = own();
  EXPECT_TRUE(checkUpload(toJson(o).dump(), o, EnvelopeConfig::builtin(), accepted).empty());
  EXPECT_EQ(paramsHash(accepted), paramsHash(o));
}

TEST(ControllerEnvelope, TheIssuesSetsAreRefusedNamingEachField) {
  // simulation.diverge_error = 10, singularity margins 0, another geometry, gravity 1e6.
  const auto v = upload([](nlohmann::json& j) {
    j["simulation"]["diverge_error"] = 10;
    j["robot"]["min_leg_sin"] = 0;
    j["robot"]["min_rod_sin"] = 0;
    j["robot"]["crank"] = {0.3, 0.25};
    j["robot"]["gravity"] = {0, 1e6};
  });
  // The engine's own bound on gravity (the schema's physical range) comes first, then every
  // envelope violation, gravity's included.
  EXPECT_EQ(fields(v), (std::vector<std::string>{"robot.gravity[1]", "robot.crank[0]",
                                                 "robot.gravity[1]", "robot.min_leg_sin",
                                                 "robot.min_rod_sin", "simulation.diverge_error"}));
  ASSERT_EQ(v.size(), 6u);
  EXPECT_EQ(v[0].bound, "each coordinate in [-1000, 1000] m/s^2");
  EXPECT_EQ(v[0].value, "1000000.0");
  EXPECT_EQ(v[1].bound, "= the controller's own 0.25 (the robot's geometry)");
  EXPECT_EQ(v[1].value, "0.3");
  EXPECT_EQ(v[2].value, "1000000.0");
  EXPECT_EQ(v[2].bound, "= the controller's own 0.0 (the robot's gravity)");
  EXPECT_EQ(v[3].bound, ">= 0.05 (the controller's own: the singularity margins)");
  EXPECT_EQ(v[5].bound, "<= 0.25 (the controller's own: the divergence bound)");
  EXPECT_EQ(v[5].message,
            "expected simulation.diverge_error at most 0.25, the controller's own (the divergence "
            "bound), got 10");
}

TEST(ControllerEnvelope, MassesTorqueTsPlantAndLists) {
  const auto v = upload([](nlohmann::json& j) {
    j["robot"]["masses"][3]["m"] = 0.5;
    j["robot"]["I_m"] = 1e-3;
    j["robot"]["tau_max"] = {20, 25};
    j["controller"]["Ts"] = 0.001;
    j["plant"]["type"] = "bullet";
    j["robot"]["A"] = {{-0.1, 0.0}, {0.12, 0.0}};
  });
  EXPECT_EQ(fields(v),
            (std::vector<std::string>{"robot.A[1][0]", "robot.masses[3].m", "robot.I_m",
                                      "robot.tau_max[1]", "controller.Ts", "plant.type"}));
  EXPECT_EQ(v[5].value, "\"bullet\"");
  // A list of another length is named as a whole.
  const auto w = upload([](nlohmann::json& j) { j["robot"]["masses"].erase(0); });
  ASSERT_EQ(fields(w), (std::vector<std::string>{"robot.masses"}));
  EXPECT_EQ(w[0].bound, "= the controller's own 7 elements, got 6 (the robot's masses)");
}

TEST(ControllerEnvelope, ScenarioFileIsRefusedAndNeverOpened) {
  // A FIFO would block, /dev/zero would never end: the name alone is refused.
  for (const std::string& file : {"/dev/zero", "/tmp/does-not-exist.json", "\xff\xfe.png"}) {
    const auto v = upload([&](nlohmann::json& j) { j["scenario"]["file"] = "scenario.json"; });
    ASSERT_EQ(fields(v), (std::vector<std::string>{"scenario.file"}));
    ParamSet p = own();
    p.scenario.file = file;
    const auto e = checkEnvelope(p, own(), EnvelopeConfig::builtin());
    ASSERT_EQ(fields(e), (std::vector<std::string>{"scenario.file"}));
    EXPECT_TRUE(isValidUtf8(e[0].value));
    EXPECT_EQ(e[0].message.find("cannot open"), std::string::npos);
  }
}

TEST(ControllerEnvelope, EngineAndEnvelopeViolationsAreAllListed) {
  const auto v = upload([](nlohmann::json& j) {
    j["controller"]["D"] = 50;           // engine [0.05, 10] and envelope [0.3, 2]
    j["anti_windup"]["T2"] = 0.02;       // engine: < T1
    j["robot"]["gravity"] = {0, -9.81};  // envelope: = own
  });
  EXPECT_EQ(fields(v), (std::vector<std::string>{"controller.D", "anti_windup.T2",
                                                 "robot.gravity[1]", "controller.D"}));
  // Everything fits a PARAMS_REJECTED.
  link::ParamsRejected r;
  r.requestSeq = 3;
  r.violations = v;
  EXPECT_FALSE(r.check().has_value()) << r.check()->message;
}

TEST(ControllerEnvelope, AtMost256AndTextsTheLinkCanCarry) {
  nlohmann::json j = toJson(own());
  j["scenario"] = {{"builtin", "custom"}, {"start", {0.1, 0.25}}};
  nlohmann::json segs = nlohmann::json::array();
  for (int i = 0; i < 2000; ++i) segs.push_back({{"type", "rest"}, {"duration", -1}});
  j["scenario"]["segments"] = segs;
  ParamSet accepted;
  const auto v = checkUpload(j.dump(), own(), EnvelopeConfig::builtin(), accepted);
  ASSERT_EQ(v.size(), link::kMaxViolations);
  link::ParamsRejected r;
  r.violations = v;
  EXPECT_FALSE(r.check().has_value());
  // Invalid UTF-8 and syntax errors are quoted back as valid UTF-8.
  for (const std::string& text : {std::string("{\"format\":\"\xff\"}"), std::string("\xff"),
                                  std::string("{\"x\xc3\":1}"), std::string(5000, '[')}) {
    const auto e = checkUpload(text, own(), EnvelopeConfig::builtin(), accepted);
    ASSERT_FALSE(e.empty());
    link::ParamsRejected rr;
    rr.violations = e;
    EXPECT_FALSE(rr.check().has_value()) << rr.check()->message;
  }
  const link::ParamViolation m =
      makeViolation(std::string(3000, 'f'), "b", std::string(3000, '\x01'), "");
  EXPECT_LE(m.field.size(), link::kMaxViolationTextBytes);
  EXPECT_LE(m.value.size(), link::kMaxViolationTextBytes);
  EXPECT_FALSE(m.message.empty());
}

TEST(ControllerEnvelope, ConfiguredRangesModesAndPlants) {
  EnvelopeConfig cfg = EnvelopeConfig::builtin();
  cfg.fields["controller.D"] = {0.5, 0.8};
  cfg.modes = {"awca", "awcs"};
  const auto v = upload(
      [](nlohmann::json& j) {
        j["controller"]["D"] = 0.95;
        j["anti_windup"]["mode"] = "clamping";
      },
      cfg);
  ASSERT_EQ(fields(v), (std::vector<std::string>{"controller.D", "anti_windup.mode"}));
  EXPECT_EQ(v[0].bound, "[0.5, 0.8]");
  EXPECT_EQ(v[0].value, "0.95");
}

}  // namespace
}  // namespace fivebar::controller
