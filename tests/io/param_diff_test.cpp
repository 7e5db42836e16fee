// diffJson: the field-by-field comparison the studio shows before an upload.
#include <gtest/gtest.h>

#include "core/params/param_diff.hpp"
#include "core/params/param_json.hpp"
#include "core/params/param_set.hpp"

namespace fivebar {
namespace {

using nlohmann::json;

TEST(ParamDiff, EqualSetsHaveNoDifference) {
  const json a = toJson(ParamSet{});
  EXPECT_TRUE(diffJson(a, a).empty());
  // Numbers compare by value, whatever their JSON spelling.
  EXPECT_TRUE(diffJson(json::parse(R"({"a": 1})"), json::parse(R"({"a": 1.0})")).empty());
}

TEST(ParamDiff, NamesEveryChangedLeafByItsDottedPath) {
  ParamSet p;
  json a = toJson(p);
  p.controller.D = 0.9;
  p.plant.type = PlantType::Bullet;
  json b = toJson(p);
  const auto d = diffJson(a, b);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].path, "controller.D");
  EXPECT_EQ(d[0].after.get<double>(), 0.9);
  EXPECT_EQ(d[1].path, "plant.type");
  EXPECT_EQ(d[1].before, "model");
  EXPECT_EQ(d[1].after, "bullet");
}

TEST(ParamDiff, ArraysElementByElementAndAbsentMembers) {
  const json a = json::parse(R"({"s": {"to": [0.1, 0.2], "n": [1, 2]}, "gone": true})");
  const json b = json::parse(R"({"s": {"to": [0.1, 0.25], "n": [1, 2, 3]}, "new": null})");
  const auto d = diffJson(a, b);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(d[0].path, "gone");
  EXPECT_TRUE(d[0].after.is_discarded());
  EXPECT_EQ(diffValueText(d[0].after), "(absent)");
  EXPECT_EQ(d[1].path, "new");
  EXPECT_TRUE(d[1].before.is_discarded());
  EXPECT_TRUE(d[1].after.is_null());
  EXPECT_EQ(d[2].path, "s.n");  // different lengths: one difference
  EXPECT_EQ(diffValueText(d[2].after), "[1,2,3]");
  EXPECT_EQ(d[3].path, "s.to[1]");
}

TEST(ParamDiff, DifferentTypesAreOneDifference) {
  const auto d = diffJson(json::parse(R"({"a": {"b": 1}})"), json::parse(R"({"a": 5})"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].path, "a");
  EXPECT_TRUE(diffJson(json(3), json("3")).size() == 1);
}

}  // namespace
}  // namespace fivebar
