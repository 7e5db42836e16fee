// validateAll: every violation of a set, in validate()'s order, the first being exactly what
// validate() throws; bounded by the limit (PARAMS_REJECTED carries at most 256).

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/params/param_json.hpp"
#include "core/params/param_validate.hpp"

namespace fivebar {
namespace {

ParamError thrownBy(const ParamSet& p) {
  try {
    validate(p);
  } catch (const ParamError& e) {
    return e;
  }
  return ParamError("", "", "nothing thrown");
}

TEST(ValidateAll, ValidSetHasNone) {
  EXPECT_TRUE(validateAll(ParamSet{}).empty());
}

TEST(ValidateAll, ListsEveryViolationFirstAsValidateThrows) {
  ParamSet p;
  p.controller.D = 50;             // static bound [0.05, 10]
  p.anti_windup.T2 = 0.02;         // cross bound < anti_windup.T1 (0.007)
  p.saturation.u_max = {0.0, -1};  // both elements
  p.robot.masses[2].m = -3;        // an element of a list
  p.simulation.diverge_error = 1e-9;
  const std::vector<ParamError> all = validateAll(p);
  std::vector<std::string> fields;
  for (const ParamError& e : all) fields.push_back(e.field());
  EXPECT_EQ(fields, (std::vector<std::string>{"robot.masses[2].m", "controller.D", "anti_windup.T2",
                                              "saturation.u_max[0]", "saturation.u_max[1]",
                                              "simulation.diverge_error"}));
  const ParamError first = thrownBy(p);
  EXPECT_EQ(all.front().field(), first.field());
  EXPECT_EQ(all.front().bound(), first.bound());
  EXPECT_EQ(all.front().value(), first.value());
  EXPECT_STREQ(all.front().what(), first.what());
  EXPECT_EQ(all[2].bound(), "< anti_windup.T1 (0.007 s)");
  EXPECT_EQ(all[2].value(), "0.02");
  // Fixing the first one, validate() throws the next one.
  p.robot.masses[2].m = 0.075;
  EXPECT_EQ(thrownBy(p).field(), "controller.D");
  EXPECT_EQ(validateAll(p).size(), all.size() - 1);
}

TEST(ValidateAll, StopsAtTheLimit) {
  ParamSet p;
  p.scenario.builtin = ScenarioKind::Custom;
  p.scenario.segments.resize(1000);
  for (SegmentSpec& s : p.scenario.segments) s.duration = -1;
  const std::vector<ParamError> all = validateAll(p);
  ASSERT_EQ(all.size(), 256u);
  EXPECT_EQ(all.front().field(), "scenario.segments[0].duration");
  EXPECT_EQ(validateAll(p, 3).size(), 3u);
  EXPECT_EQ(thrownBy(p).field(), all.front().field());
}

TEST(ValidateAll, ReadWithoutBoundsThenValidateAll) {
  const nlohmann::json j = nlohmann::json::parse(
      R"({"format": "fivebar-params", "controller": {"D": 50}, "anti_windup": {"T1": -1}})");
  EXPECT_THROW(paramsFromJson(j), ParamError);
  const ParamSet p = readParamsJson(j);
  EXPECT_EQ(p.controller.D, 50);
  const std::vector<ParamError> all = validateAll(p);
  ASSERT_GE(all.size(), 2u);
  EXPECT_EQ(all[0].field(), "controller.D");
  EXPECT_EQ(all[1].field(), "anti_windup.T1");
  // Type errors still stop the reading at the first.
  EXPECT_THROW(readParamsJson(nlohmann::json::parse(R"({"controller": {"D": "x"}})")), ParamError);
}

}  // namespace
}  // namespace fivebar
