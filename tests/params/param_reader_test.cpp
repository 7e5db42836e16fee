// The parameter JSON reader's bounds (issue #13): nesting at most kMaxParamJsonDepth without
// recursion on the input's depth, duplicate keys refused, positions and fields named, bounded
// messages, and the physics' lower bounds (no denormal time constant).
#include <gtest/gtest.h>

#include "core/common/error.hpp"
#include "core/params/param_json.hpp"
#include "core/params/schema.hpp"

namespace {

using namespace fivebar;

ParamError refusal(const std::string& text, const std::string& source = "p.json") {
  try {
    paramsFromText(text, source);
  } catch (const ParamError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted: " << text.substr(0, 200);
  return ParamError("", "", "");
}

std::string nested(std::size_t depth, const std::string& open, const std::string& close,
                   const std::string& inner = "") {
  std::string s;
  for (std::size_t i = 0; i < depth; ++i) s += open;
  s += inner;
  for (std::size_t i = 0; i < depth; ++i) s += close;
  return s;
}

TEST(ParamJsonReader, NestingUpToTheBoundParsesBeyondItIsRefused) {
  EXPECT_EQ(kMaxParamJsonDepth, 64u);
  EXPECT_NO_THROW(parseJsonText(nested(64, "[", "]"), "ok"));
  try {
    parseJsonText(nested(65, "[", "]"), "deep.json");
    FAIL() << "65 levels accepted";
  } catch (const ParamError& e) {
    EXPECT_NE(e.bound().find("at most 64"), std::string::npos) << e.what();
    EXPECT_NE(e.detail().find("deep.json at line 1, column 65"), std::string::npos) << e.what();
  }
}

TEST(ParamJsonReader, AHundredThousandLevelsAreRefusedCleanly) {
  for (const std::string& text :
       {nested(100000, "[", "]"), nested(100000, "[", ""), nested(100000, "{\"a\":", "}", "1"),
        "{\"controller\": " + nested(100000, "{\"x\": [", "]}", "0") + "}"}) {
    const ParamError e = refusal(text);
    EXPECT_NE(e.bound().find("nesting of at most 64"), std::string::npos) << e.what();
    EXPECT_LT(std::string(e.what()).size(), 1000u);
  }
  const ParamError e = refusal("{\"controller\": " + nested(100000, "{\"a\": ", "}", "1") + "}");
  EXPECT_EQ(e.field().substr(0, 24), "controller.a.a.a.a.a.a.a");
}

TEST(ParamJsonReader, DuplicateKeysAreRefusedWithTheirPathAndLine) {
  ParamError e = refusal("{\"controller\": {\n \"D\": -5,\n \"D\": 0.7}}");
  EXPECT_EQ(e.field(), "controller.D");
  EXPECT_EQ(e.bound(), "each key once in an object");
  EXPECT_NE(e.detail().find("p.json at line 3"), std::string::npos) << e.what();
  e = refusal(R"({"scenario": {"builtin": "custom", "segments": [{"type": "rest"}, )"
              R"({"type": "rest", "duration": 1, "duration": 1}]}})");
  EXPECT_EQ(e.field(), "scenario.segments[1].duration");
  e = refusal(R"({"format": "fivebar-params", "format": "fivebar-params"})");
  EXPECT_EQ(e.field(), "format");
}

TEST(ParamJsonReader, SyntaxAndRangeErrorsNameSourceLineAndColumn) {
  ParamError e = refusal("{\n  \"controller\": {\"D\": 0.7,}\n}");
  EXPECT_EQ(e.field(), "p.json");
  EXPECT_NE(e.value().find("line 2, column"), std::string::npos) << e.what();
  e = refusal("{\"controller\":\n {\"D\": 1e999}}");
  EXPECT_EQ(e.field(), "controller.D");
  EXPECT_EQ(e.bound(), "a finite number");
  EXPECT_NE(e.detail().find("p.json at line 2"), std::string::npos) << e.what();
}

TEST(ParamJsonReader, ValidationErrorsNameTheSource) {
  const ParamError e = refusal(R"({"controller": {"D": 99}})", "mine.json");
  EXPECT_EQ(e.field(), "controller.D");
  EXPECT_NE(e.detail().find("in mine.json"), std::string::npos) << e.what();
}

TEST(ParamJsonReader, MessagesNeverEchoAHugeKeyOrValue) {
  const std::string key(1 << 20, 'k');
  ParamError e = refusal("{\"" + key + "\": 1}");
  EXPECT_LT(std::string(e.what()).size(), 1000u);
  e = refusal("{\"controller\": {\"" + key + "\": 1}}");
  EXPECT_LT(std::string(e.what()).size(), 1000u);
  e = refusal("{\"controller\": {\"D\": \"" + key + "\"}}");
  EXPECT_LT(std::string(e.what()).size(), 1000u);
  EXPECT_EQ(shortText(std::string(100, 'x')), std::string(80, 'x') + "...");
  EXPECT_EQ(shortText("short"), "short");
}

TEST(ParamJsonReader, ParsesAsNlohmannDoes) {
  const std::string text = toJson(ParamSet{}).dump(2);
  EXPECT_EQ(parseJsonText(text, "defaults"), nlohmann::json::parse(text));
  EXPECT_EQ(parseJsonText(R"([1, -2, 18446744073709551615, 0.1, "s", true, null, {}])", "x"),
            nlohmann::json::parse(R"([1, -2, 18446744073709551615, 0.1, "s", true, null, {}])"));
}

TEST(PhysicalBounds, NoDenormalTimeConstant) {
  ParamError e = refusal(R"({"anti_windup": {"T2": 5e-324}})");
  EXPECT_EQ(e.field(), "anti_windup.T2");
  EXPECT_EQ(e.bound(), ">= 1e-06 s");
  e = refusal(R"({"anti_windup": {"T1": 5e-324, "T2": 1e-7}})");
  EXPECT_EQ(e.field(), "anti_windup.T1");
  EXPECT_EQ(e.bound(), "in [1e-05, 10] s");
  EXPECT_NO_THROW(paramsFromText(R"({"anti_windup": {"T1": 1e-5, "T2": 1e-6}})"));
}

TEST(PhysicalBounds, ScenarioValuesKeepEveryIntermediateFinite) {
  const std::string head = R"({"scenario": {"builtin": "custom", "start": [0, 0.3], "segments": [)";
  ParamError e = refusal(head + R"({"type": "arc", "center": [0, 0.25], "angle": 1e300}]}})");
  EXPECT_EQ(e.field(), "scenario.segments[0].angle");
  EXPECT_EQ(e.bound(), "in [-1000, 1000] rad");
  e = refusal(head + R"({"type": "line", "to": [0, 1e300], "duration": 1}]}})");
  EXPECT_EQ(e.field(), "scenario.segments[0].to[1]");
  EXPECT_EQ(e.bound(), "each coordinate in [-1000, 1000] m");
  e = refusal(head + R"({"type": "rest", "duration": 5e-324}]}})");
  EXPECT_EQ(e.field(), "scenario.segments[0].duration");
  EXPECT_EQ(e.bound(), "0, or in [1e-06, 3600] s");
  e = refusal(head + R"({"type": "line", "to": [0, 0.31], "peak_accel": 1e-300}]}})");
  EXPECT_EQ(e.field(), "scenario.segments[0].peak_accel");
  e = refusal(R"({"robot": {"gravity": [0, 1e300]}})");
  EXPECT_EQ(e.field(), "robot.gravity[1]");
}

TEST(ScenarioFileBounds, AFilesOwnFieldsAreValidatedAsASetsAre) {
  const auto refusedScenario = [](const std::string& text) {
    try {
      scenarioFromJson(parseJsonText(text, "s.json"), "s.json");
    } catch (const ParamError& e) {
      return e;
    }
    ADD_FAILURE() << "accepted: " << text;
    return ParamError("", "", "");
  };
  ParamError e =
      refusedScenario(R"({"speed_factor": 500, "segments": [{"type": "rest", "duration": 1}]})");
  EXPECT_EQ(e.field(), "s.json: speed_factor");
  EXPECT_EQ(e.bound(), "in [0.01, 100]");
  e = refusedScenario(R"({"segments": [{"type": "rest", "duration": 5e-324}]})");
  EXPECT_EQ(e.field(), "s.json: segments[0].duration");
  e = refusedScenario(R"({"start": [1e300, 0], "segments": [{"type": "rest", "duration": 1}]})");
  EXPECT_EQ(e.field(), "s.json: start[0]");
  e = refusedScenario(R"({"segments": [{"type": "rest", "duration": 1}], "segments": []})");
  EXPECT_EQ(e.field(), "segments");
  EXPECT_EQ(e.bound(), "each key once in an object");
}

}  // namespace
