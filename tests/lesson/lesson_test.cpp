// Lessons (issue #16): the format read strictly (refusals name the step and the field), the
// checks' grammar, a failing claim reported as such (also by `fivebar lesson check`: exit 1),
// steps independent of each other, exercises, and every built-in lesson's JSON round trip.
// `fivebar lesson check ID` for every built-in lesson is a CTest of its own (LessonCheck.*).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/lesson/check_expr.hpp"
#include "core/lesson/lesson.hpp"
#include "core/params/schema.hpp"
#include "tests/lesson/lesson_cli.hpp"
#include "tests/robustness/robustness_support.hpp"

namespace {

using nlohmann::json;
using namespace fivebar;
using namespace fivebar::lesson;

/// A small valid lesson: two steps on the ideal plant at 0.8x (nothing saturates).
json smallLesson() {
  return json::parse(R"({
    "format": "fivebar-lesson", "version": 1, "id": "t", "title": "Test",
    "params": {"plant.type": "ideal", "scenario.speed_factor": 0.8},
    "steps": [
      {"title": "one", "text": "<p>a</p>", "params": {"controller.D": 0.5},
       "modes": ["linear", "awca"], "plots": ["workspace", "nyquist"],
       "views": [{"plot": "nyquist", "x_range": [-3, 1], "focus": "awca"}],
       "annotations": [{"plot": "workspace", "kind": "label", "x0": 0.1, "y0": 0.2, "text": "E"}],
       "checks": ["awca settles", "awca.d_max < 1 mm"]},
      {"title": "two", "text": "b", "params": {"anti_windup.T1": 0.02},
       "checks": ["not saturated diverges"],
       "exercise": {"question": "q", "kind": "number", "answer": 7, "tolerance": 0.1,
                    "unit": "ms", "explanation": "e"}}
    ]})");
}

/// The ParamError of parsing j (or an empty field when it parses).
std::string refusal(const json& j, std::string* message = nullptr) {
  try {
    parseLesson(j.dump(), "my.json");
  } catch (const ParamError& e) {
    if (message) *message = e.what();
    return e.field();
  }
  return "";
}

TEST(Lesson, SmallLessonParses) {
  const Lesson l = parseLesson(smallLesson().dump(), "my.json");
  EXPECT_EQ(l.id, "t");
  ASSERT_EQ(l.steps.size(), 2u);
  EXPECT_EQ(l.steps[0].views.at(0).x_range->first, -3);
  EXPECT_EQ(l.steps[0].views.at(0).focus, "awca");
  EXPECT_FALSE(l.steps[0].views.at(0).y_range.has_value());
  EXPECT_EQ(l.steps[0].annotations.at(0).kind, "label");
  EXPECT_EQ(l.steps[1].exercise->kind, "number");
}

TEST(Lesson, IdDefaultsToTheFileBaseName) {
  json j = smallLesson();
  j.erase("id");
  EXPECT_EQ(parseLesson(j.dump(), "/some/where/my-lesson.json").id, "my-lesson");
}

TEST(Lesson, UnknownFieldsAreRefusedNamingStepAndField) {
  json j = smallLesson();
  j["steps"][1]["foo"] = 1;
  EXPECT_EQ(refusal(j), "steps[1].foo");
  j = smallLesson();
  j["colour"] = "red";
  EXPECT_EQ(refusal(j), "colour");
  j = smallLesson();
  j["steps"][0]["views"][0]["zoom"] = 2;
  EXPECT_EQ(refusal(j), "steps[0].views[0].zoom");
  j = smallLesson();
  j["steps"][1]["exercise"]["hint"] = "x";
  EXPECT_EQ(refusal(j), "steps[1].exercise.hint");
}

TEST(Lesson, BadParameterPathsAndValuesAreRefusedNamingStepAndField) {
  std::string msg;
  json j = smallLesson();
  j["steps"][1]["params"]["anti_windup.T9"] = 0.01;
  EXPECT_EQ(refusal(j, &msg), "steps[1].params.anti_windup.T9");
  EXPECT_NE(msg.find("my.json"), std::string::npos) << msg;  // the file is named
  j = smallLesson();
  j["steps"][0]["params"]["controller.D"] = -1;  // out of the schema's bounds
  EXPECT_EQ(refusal(j, &msg), "steps[0].params.controller.D");
  EXPECT_NE(msg.find(findFieldSpec("controller.D")->boundText()), std::string::npos) << msg;
  EXPECT_NE(msg.find("-1"), std::string::npos) << msg;
  j = smallLesson();
  j["steps"][1]["params"]["anti_windup.T2"] = 0.05;  // T2 < T1 = 0.02 broken (cross-field)
  EXPECT_EQ(refusal(j), "steps[1].params.anti_windup.T2");
  j = smallLesson();
  j["steps"][1]["params"]["saturation.mode"] = "sideways";  // not a name of the enum
  EXPECT_EQ(refusal(j), "steps[1].params.saturation.mode");
  j = smallLesson();
  j["steps"][1]["params"]["governor.enabled"] = 1;  // a flag is true or false
  EXPECT_EQ(refusal(j), "steps[1].params.governor.enabled");
  j = smallLesson();
  j["params"]["saturation.u_max"] = json::array({25, -3});
  EXPECT_EQ(refusal(j), "params.saturation.u_max");
  j = smallLesson();
  j["steps"][0]["params"]["scenario.file"] = "x.json";
  EXPECT_EQ(refusal(j), "steps[0].params.scenario.file");
}

TEST(Lesson, BadPlotsModesViewsAndExercisesAreRefused) {
  json j = smallLesson();
  j["steps"][0]["plots"][1] = "bode";
  EXPECT_EQ(refusal(j), "steps[0].plots[1]");
  j = smallLesson();
  j["steps"][0]["views"][0]["plot"] = "bode";
  EXPECT_EQ(refusal(j), "steps[0].views[0].plot");
  j = smallLesson();
  j["steps"][0]["modes"][0] = "fast";
  EXPECT_EQ(refusal(j), "steps[0].modes[0]");
  j = smallLesson();
  j["steps"][0]["views"][0]["x_range"] = json::array({1, -3});
  EXPECT_EQ(refusal(j), "steps[0].views[0].x_range");
  j = smallLesson();
  j["steps"][0]["annotations"][0]["kind"] = "circle";
  EXPECT_EQ(refusal(j), "steps[0].annotations[0].kind");
  j = smallLesson();
  j["steps"][1]["exercise"] = {{"question", "q"},
                               {"kind", "choice"},
                               {"choices", {"a", "b"}},
                               {"answer", 2},
                               {"explanation", "e"}};
  EXPECT_EQ(refusal(j), "steps[1].exercise.answer");
  j = smallLesson();
  j["steps"][1]["exercise"]["tolerance"] = -1;
  EXPECT_EQ(refusal(j), "steps[1].exercise.tolerance");
  j = smallLesson();
  j["steps"][1].erase("title");
  EXPECT_EQ(refusal(j), "steps[1].title");
  j = smallLesson();
  j["steps"] = json::array();
  EXPECT_EQ(refusal(j), "steps");
  j = smallLesson();
  j["format"] = "fivebar-params";
  EXPECT_EQ(refusal(j), "format");
}

TEST(Lesson, BadChecksAreRefusedAtLoadTime) {
  for (const char* bad :
       {"awca.d_max < ", "awca.d_maximum < 1", "fast settles", "awca settle", "awca.d_max = 1",
        "awca.d_max < 1 s", "awca.d_max < 1 furlong", "hb.awca.side.limit_cycle",
        "hb.awca.full.limit", "max_overload(awca) in [2, 1]", "max_overload(awca) in [1, 2",
        "awca settles and more", "margins.velocity.phase < 1", "norms.Hdelta_L2 > 0", "",
        "awca.d_max < nan"}) {
    json j = smallLesson();
    j["steps"][1]["checks"][0] = bad;
    EXPECT_EQ(refusal(j), "steps[1].checks[0]") << bad;
  }
}

TEST(Lesson, CheckGrammar) {
  const ParsedCheck a = parseCheck("awca.d_lat_max < 0.01 * awcs.d_lat_max", "c");
  EXPECT_EQ(a.kind, ParsedCheck::Kind::Compare);
  EXPECT_EQ(a.lhs.mode, AwMode::Awca);
  EXPECT_EQ(a.lhs.metric, "d_lat_max");
  EXPECT_EQ(a.op, "<");
  EXPECT_DOUBLE_EQ(a.number, 0.01);
  ASSERT_TRUE(a.rhs.has_value());
  EXPECT_EQ(a.rhs->mode, AwMode::Awcs);
  const ParsedCheck u = parseCheck("awca.overshoot <= 1 mm", "c");
  EXPECT_DOUBLE_EQ(u.number, 1e-3);
  EXPECT_FALSE(u.rhs.has_value());
  EXPECT_DOUBLE_EQ(parseCheck("awca.area < 2 mm^2", "c").number, 2e-6);
  EXPECT_DOUBLE_EQ(parseCheck("awca.cycle_time > 700 ms", "c").number, 0.7);
  EXPECT_DOUBLE_EQ(parseCheck("awca.d_max >= 3 µm", "c").number, 3e-6);
  const ParsedCheck m = parseCheck("awca.d_max > awcs.d_max", "c");
  EXPECT_DOUBLE_EQ(m.number, 1);
  ASSERT_TRUE(m.rhs.has_value());
  const ParsedCheck h = parseCheck("not hb.linear.velocity.limit_cycle", "c");
  EXPECT_EQ(h.kind, ParsedCheck::Kind::LimitCycle);
  EXPECT_TRUE(h.negated);
  EXPECT_EQ(h.view, "velocity");
  const ParsedCheck o = parseCheck("max_overload(saturated) in [1.0, 1.1]", "c");
  EXPECT_EQ(o.kind, ParsedCheck::Kind::MaxOverloadIn);
  EXPECT_EQ(o.mode, AwMode::Saturated);
  EXPECT_DOUBLE_EQ(o.hi, 1.1);
  EXPECT_EQ(parseCheck("hb.linear.full.uhat_rel > 5", "c").kind, ParsedCheck::Kind::HbValue);
  EXPECT_EQ(parseCheck("margins.position.w_c < 50", "c").kind, ParsedCheck::Kind::Margin);
  EXPECT_EQ(parseCheck("norms.Hdelta_L1 > -1e-3", "c").kind, ParsedCheck::Kind::Norm);
  EXPECT_EQ(parseCheck("saturated diverges", "c").kind, ParsedCheck::Kind::Diverges);
}

TEST(Lesson, OversizedTextIsRefusedBeforeParsing) {
  const std::string big(kMaxLessonBytes + 1, ' ');
  try {
    parseLesson(big, "big.json");
    FAIL() << "accepted";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("1 MiB"), std::string::npos) << e.what();
  }
}

TEST(Lesson, ReadLessonFileNamesTheFile) {
  fivebar::robustness::Scratch s;
  json j = smallLesson();
  j["steps"][0]["bar"] = true;
  s.write("l.json", j.dump());
  try {
    readLessonFile((s / "l.json").string());
    FAIL() << "accepted";
  } catch (const ParamError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("l.json"), std::string::npos) << w;
    EXPECT_NE(w.find("steps[0].bar"), std::string::npos) << w;
  }
  EXPECT_THROW(readLessonFile(s.dir().string()), ParamError);  // a directory
  s.write("ok.json", smallLesson().dump());
  EXPECT_EQ(readLessonFile((s / "ok.json").string()).steps.size(), 2u);
}

TEST(Lesson, StepsAreIndependent) {
  const Lesson l = parseLesson(smallLesson().dump(), "my.json");
  const ParamSet base = lessonBaseSet();
  const ParamSet s0 = applyStep(base, l, 0), s1 = applyStep(base, l, 1);
  // The lesson's params in both.
  EXPECT_EQ(s0.plant.type, PlantType::Ideal);
  EXPECT_EQ(s1.plant.type, PlantType::Ideal);
  EXPECT_DOUBLE_EQ(s1.scenario.speed_factor, 0.8);
  // Each step's own params only in its set: step 1 keeps the base's D, not step 0's.
  EXPECT_DOUBLE_EQ(s0.controller.D, 0.5);
  EXPECT_DOUBLE_EQ(s1.controller.D, base.controller.D);
  EXPECT_DOUBLE_EQ(s1.anti_windup.T1, 0.02);
  EXPECT_DOUBLE_EQ(s0.anti_windup.T1, base.anti_windup.T1);
  // Applying step 1 after step 0 (to step 0's set) would carry D = 0.5: the API takes the base.
  EXPECT_DOUBLE_EQ(applyStep(s0, l, 1).controller.D, 0.5);
  EXPECT_THROW(applyStep(base, l, 2), ParamError);
  EXPECT_THROW(applyStep(base, l, -1), ParamError);
}

TEST(Lesson, ExerciseIsRight) {
  Exercise c;
  c.kind = "choice";
  c.choices = {"a", "b", "c"};
  c.answer_index = 1;
  EXPECT_TRUE(c.isRight("1"));
  EXPECT_TRUE(c.isRight(" 1 "));
  EXPECT_FALSE(c.isRight("0"));
  EXPECT_FALSE(c.isRight("2"));
  EXPECT_FALSE(c.isRight("1.0"));
  EXPECT_FALSE(c.isRight("b"));
  EXPECT_FALSE(c.isRight(""));
  Exercise n;
  n.kind = "number";
  n.answer = 7;
  n.tolerance = 0.1;
  EXPECT_TRUE(n.isRight("7"));
  EXPECT_TRUE(n.isRight("7.05"));
  EXPECT_TRUE(n.isRight("6.9"));
  EXPECT_TRUE(n.isRight("+7"));
  EXPECT_FALSE(n.isRight("7.2"));
  EXPECT_FALSE(n.isRight("6,95"));  // the studio converts the locale's separator
  EXPECT_FALSE(n.isRight("nan"));
  EXPECT_FALSE(n.isRight("7 ms"));
  EXPECT_FALSE(n.isRight(""));
}

TEST(Lesson, ChecksPassAndFailWithTheValuesFound) {
  json j = smallLesson();
  j["steps"][0]["checks"] = {"awca settles", "awca.d_max < 1 um", "linear.u_peak < 25",
                             "not awca diverges", "awca.d_max > 0.5 * awca.d_max"};
  const Lesson l = parseLesson(j.dump(), "my.json");
  const std::vector<CheckResult> r = evaluateChecks(lessonBaseSet(), l, 0);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_TRUE(r[0].passed) << r[0].reason;
  // A false claim: the ideal plant at 0.8x tracks to micrometres, but not below 1 um.
  EXPECT_FALSE(r[1].passed) << r[1].reason;
  EXPECT_NE(r[1].reason.find("awca.d_max = "), std::string::npos) << r[1].reason;
  EXPECT_NE(r[1].reason.find("bound < 1e-06 m"), std::string::npos) << r[1].reason;
  EXPECT_TRUE(r[2].passed) << r[2].reason;
  EXPECT_TRUE(r[3].passed) << r[3].reason;
  EXPECT_TRUE(r[4].passed) << r[4].reason;
  for (const CheckResult& c : r) EXPECT_FALSE(c.cancelled);
}

TEST(Lesson, AVerdictThatDoesNotApplyDecidesNothingNotEvenItsNegation) {
  // Clamping has no LTI loop around the saturation: harmonic balance says nothing of it, so
  // "not hb.clamping.full.limit_cycle" must not pass for that reason (nor its margin compare).
  json j = smallLesson();
  j["steps"][0]["checks"] = {"not hb.clamping.full.limit_cycle", "hb.clamping.full.limit_cycle",
                             "hb.clamping.velocity.margin > 0", "not hb.awca.full.limit_cycle"};
  const Lesson l = parseLesson(j.dump(), "my.json");
  const std::vector<CheckResult> r = evaluateChecks(lessonBaseSet(), l, 0);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_FALSE(r[0].passed) << r[0].reason;
  EXPECT_NE(r[0].reason.find("not applicable"), std::string::npos) << r[0].reason;
  EXPECT_FALSE(r[1].passed) << r[1].reason;
  EXPECT_FALSE(r[2].passed) << r[2].reason;
  EXPECT_TRUE(r[3].passed) << r[3].reason;  // an applicable verdict still decides
}

TEST(Lesson, CancelledChecksAreNotPassed) {
  const Lesson l = parseLesson(smallLesson().dump(), "my.json");
  const std::vector<CheckResult> r = evaluateChecks(lessonBaseSet(), l, 0, [] { return true; });
  ASSERT_EQ(r.size(), 2u);
  for (const CheckResult& c : r) {
    EXPECT_TRUE(c.cancelled);
    EXPECT_FALSE(c.passed);
  }
}

TEST(Lesson, BuiltinLessons) {
  const std::vector<Lesson>& all = builtinLessons();
  ASSERT_GE(all.size(), 7u);
  const std::vector<std::string> ids{
      "01-windup",         "02-cascade-tuning",      "03-single-axis-aw",
      "04-directionality", "05-describing-function", "06-torque-limits-bullet",
      "07-governor"};
  for (std::size_t i = 0; i < ids.size(); ++i) {
    EXPECT_EQ(all[i].id, ids[i]);
    ASSERT_NE(findBuiltinLesson(ids[i]), nullptr);
    EXPECT_GE(all[i].steps.size(), 3u) << ids[i];
    EXPECT_LE(all[i].steps.size(), 6u) << ids[i];
    bool exercise = false;
    for (const Step& s : all[i].steps) {
      exercise = exercise || s.exercise.has_value();
      EXPECT_FALSE(s.checks.empty()) << ids[i] << ": " << s.title;
      EXPECT_FALSE(s.plots.empty()) << ids[i] << ": " << s.title;
    }
    EXPECT_TRUE(exercise) << ids[i];
  }
  EXPECT_EQ(findBuiltinLesson("99-none"), nullptr);
}

TEST(Lesson, ToJsonRoundTripOfEveryBuiltinLesson) {
  for (const Lesson& l : builtinLessons()) {
    const json j = toJson(l);
    const Lesson back = parseLesson(j.dump(2), l.id + ".json");
    EXPECT_EQ(toJson(back), j) << l.id;
    EXPECT_EQ(back.steps.size(), l.steps.size());
    for (std::size_t i = 0; i < l.steps.size(); ++i) {
      EXPECT_EQ(back.steps[i].params, l.steps[i].params);
      ASSERT_EQ(back.steps[i].checks.size(), l.steps[i].checks.size());
    }
  }
}

// ---- the command line ----

using fivebar::lesson_test::cli;
using fivebar::lesson_test::Result;

TEST(LessonCli, ListShowsEveryBuiltinLesson) {
  fivebar::robustness::Scratch s;
  const Result r = cli(s, "lesson list");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const Lesson& l : builtinLessons())
    EXPECT_NE(r.out.find(l.id + "  " + l.title + "\n"), std::string::npos) << l.id;
}

TEST(LessonCli, ShowJsonIsTheLessonAsTheStudioReadsIt) {
  fivebar::robustness::Scratch s;
  const Result r = cli(s, "lesson show 04-directionality --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out), toJson(*findBuiltinLesson("04-directionality")));
  s.write("mine.json", smallLesson().dump());
  const Result f = cli(s, "lesson show mine.json --json");
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_EQ(json::parse(f.out)["title"], "Test");
  EXPECT_EQ(cli(s, "lesson show 99-none --json").code, 2);
}

TEST(LessonCli, AFailingClaimExitsOneNamingLessonStepAndCheck) {
  fivebar::robustness::Scratch s;
  json j = smallLesson();
  j["steps"][1]["checks"] = {"awca settles", "awca.overshoot > 1 m"};
  s.write("claim.json", j.dump());
  const Result r = cli(s, "lesson check claim.json");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("✓ awca settles"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("✗ awca.overshoot > 1 m"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("t steps[1] \"two\": check \"awca.overshoot > 1 m\" failed: "
                       "awca.overshoot = "),
            std::string::npos)
      << r.err;
}

TEST(LessonCli, AnInvalidFileExitsTwoNamingFileStepAndField) {
  fivebar::robustness::Scratch s;
  json j = smallLesson();
  j["steps"][1]["params"]["anti_windup.T9"] = 1;
  s.write("bad.json", j.dump());
  const Result r = cli(s, "lesson check bad.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("steps[1].params.anti_windup.T9"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_EQ(cli(s, "lesson check no-such-file.json").code, 2);
}

}  // namespace

namespace {

TEST(Lesson, EveryKindOfCheckIsEvaluated) {
  json j = smallLesson();
  j["steps"][0]["params"] = {{"scenario.speed_factor", 1.1}};
  j["steps"][0]["checks"] = {"saturated diverges",
                             "not saturated.d_max < 1 m",  // a diverged mode: no metric
                             "hb.linear.full.limit_cycle",
                             "hb.linear.full.uhat_rel > 1",
                             "not hb.awca.velocity.limit_cycle",
                             "hb.awca.velocity.uhat_rel > 1",  // no limit cycle: no value
                             "margins.velocity.phase_margin_deg > 0",
                             "norms.Hdelta_L1 > 0.00699",
                             "max_overload(awcs) in [1, 4]"};
  const Lesson l = parseLesson(j.dump(), "my.json");
  const std::vector<CheckResult> r = evaluateChecks(lessonBaseSet(), l, 0);
  ASSERT_EQ(r.size(), 9u);
  const std::vector<bool> expected{true, false, true, true, true, false, true, true, true};
  for (std::size_t i = 0; i < r.size(); ++i)
    EXPECT_EQ(r[i].passed, expected[i]) << r[i].expr << ": " << r[i].reason;
  EXPECT_NE(r[1].reason.find("saturated diverged"), std::string::npos) << r[1].reason;
  EXPECT_NE(r[2].reason.find("u^/u_max = "), std::string::npos) << r[2].reason;
  EXPECT_NE(r[5].reason.find("none"), std::string::npos) << r[5].reason;
  EXPECT_NE(r[8].reason.find("max_overload(awcs) = "), std::string::npos) << r[8].reason;
}

}  // namespace

namespace {

TEST(LessonCli, HostileFilesAreRefusedBounded) {
  fivebar::robustness::Scratch s;
  const Result dev = cli(s, "lesson check /dev/zero");  // not a regular file: not read
  EXPECT_EQ(dev.code, 2) << dev.err;
  s.write("big.json", "[" + std::string(2 << 20, ' ') + "]");
  const Result big = cli(s, "lesson check big.json");
  EXPECT_EQ(big.code, 2) << big.err;
  EXPECT_NE(big.err.find("1 MiB"), std::string::npos) << big.err;
  s.write("deep.json", std::string(100000, '[') + std::string(100000, ']'));
  const Result deep = cli(s, "lesson check deep.json");
  EXPECT_EQ(deep.code, 2) << deep.err;
  s.write("notjson.json", "{\"title\": ");
  EXPECT_EQ(cli(s, "lesson check notjson.json").code, 2);
}

}  // namespace
