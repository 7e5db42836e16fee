// Lessons as hostile input (issue #16): a lecturer's or a student's downloaded file fed to
// parseLesson / readLessonFile / `fivebar lesson check|show`. Every refusal is a ParamError
// naming the step and the field (exit 2), bounded before parsing; no crash, no hang, no blow-up;
// a lesson whose checks would hold the engine for hours is refused by its engine budget.

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/common/utf8.hpp"
#include "core/lesson/lesson.hpp"
#include "tests/lesson/lesson_cli.hpp"
#include "tests/robustness/robustness_support.hpp"

namespace {

using nlohmann::json;
using namespace fivebar;
using namespace fivebar::lesson;

/// A valid lesson with one of everything (a view, an annotation, a check, an exercise).
json base() {
  return json::parse(R"({
    "format": "fivebar-lesson", "version": 1, "title": "T",
    "params": {"plant.type": "ideal", "scenario.speed_factor": 0.8},
    "steps": [{"title": "one", "text": "a", "params": {"controller.D": 0.5},
               "modes": ["linear", "awca"], "plots": ["workspace"],
               "views": [{"plot": "nyquist", "x_range": [-3, 1]}],
               "annotations": [{"plot": "workspace", "kind": "label", "x0": 0.1, "y0": 0.2,
                                "text": "E"}],
               "checks": ["awca settles"],
               "exercise": {"question": "q", "kind": "choice", "choices": ["a", "b"],
                            "answer": 1, "explanation": "e"}}]})");
}

struct Hostile {
  const char* name;
  std::function<void(json&)> edit;
  const char* field;  ///< the field the refusal names (ParamError::field)
  const char* value;  ///< a piece of what the message says was found
};

json& step0(json& j) {
  return j["steps"][0];
}
std::function<void(json&)> param(const char* path, json v) {
  return [path, v](json& j) { step0(j)["params"][path] = v; };
}
std::function<void(json&)> check(std::string c) {
  return [c](json& j) { step0(j)["checks"] = {c}; };
}
std::function<void(json&)> exercise(const char* key, json v) {
  return [key, v](json& j) { step0(j)["exercise"][key] = v; };
}
std::function<void(json&)> numberExercise(const char* key, json v) {
  return [key, v](json& j) {
    step0(j)["exercise"] = {{"question", "q"},
                            {"kind", "number"},
                            {"answer", 1},
                            {"tolerance", 0.1},
                            {"explanation", "e"}};
    step0(j)["exercise"][key] = v;
  };
}

const std::vector<Hostile>& corpus() {
  static const std::vector<Hostile> c{
      // wrong types
      {"title number", [](json& j) { j["title"] = 5; }, "title", "number"},
      {"title null", [](json& j) { j["title"] = nullptr; }, "title", "null"},
      {"steps object",
       [](json& j) {
         j["steps"] = {{"0", 1}};
       },
       "steps", "object"},
      {"steps empty", [](json& j) { j["steps"] = json::array(); }, "steps", "0"},
      {"steps 65",
       [](json& j) {
         for (int i = 0; i < 64; ++i) j["steps"].push_back(j["steps"][0]);
       },
       "steps", "65"},
      {"step string", [](json& j) { j["steps"] = {"x"}; }, "steps[0]", "string"},
      {"params array", [](json& j) { j["params"] = {1}; }, "params", "array"},
      {"step params string", [](json& j) { step0(j)["params"] = "D=1"; }, "steps[0].params",
       "string"},
      {"modes object",
       [](json& j) {
         step0(j)["modes"] = {{"a", "linear"}};
       },
       "steps[0].modes", "object"},
      {"modes number", [](json& j) { step0(j)["modes"] = {1}; }, "steps[0].modes[0]", "number"},
      {"mode unknown", [](json& j) { step0(j)["modes"] = {"turbo"}; }, "steps[0].modes[0]",
       "turbo"},
      {"plots null", [](json& j) { step0(j)["plots"] = nullptr; }, "steps[0].plots", "null"},
      {"plot unknown", [](json& j) { step0(j)["plots"] = {"bode"}; }, "steps[0].plots[0]", "bode"},
      {"checks string", [](json& j) { step0(j)["checks"] = "awca settles"; }, "steps[0].checks",
       "string"},
      {"check number", [](json& j) { step0(j)["checks"] = {1}; }, "steps[0].checks[0]", "number"},
      {"checks 33",
       [](json& j) { step0(j)["checks"] = std::vector<std::string>(33, "awca settles"); },
       "steps[0].checks", "33"},
      // parameters
      {"number as string", param("controller.D", "0.5"), "steps[0].params.controller.D", "\"0.5\""},
      {"null", param("controller.D", nullptr), "steps[0].params.controller.D", "null"},
      {"object", param("controller.D", {{"v", 1}}), "steps[0].params.controller.D", "object"},
      {"huge", param("controller.D", 1e308), "steps[0].params.controller.D", "1e+308"},
      {"bool", param("controller.D", true), "steps[0].params.controller.D", "true"},
      {"enum number", param("plant.type", 3), "steps[0].params.plant.type", "3"},
      {"enum unknown", param("plant.type", "quantum"), "steps[0].params.plant.type", "quantum"},
      {"pair index 5", param("saturation.u_max[5]", 1), "steps[0].params.saturation.u_max[5]", "5"},
      {"pair scalar", param("saturation.u_max", 25), "steps[0].params.saturation.u_max", "25"},
      {"pair three", param("saturation.u_max", {1, 2, 3}), "steps[0].params.saturation.u_max",
       "[1, 2, 3]"},
      {"pair negative", param("saturation.u_max", {-1, 2}), "steps[0].params.saturation.u_max",
       "-1"},
      {"unknown path", param("controller.Dx", 1), "steps[0].params.controller.Dx",
       "an unknown path"},
      {"empty path", param("", 1), "steps[0].params.", "an unknown path"},
      {"a list", param("robot.masses", json::array()), "steps[0].params.robot.masses", "[]"},
      {"scenario file", param("scenario.file", "/etc/passwd"), "steps[0].params.scenario.file",
       "/etc/passwd"},
      {"segment out of range", param("scenario.segments[0].duration", 1),
       "steps[0].params.scenario.segments[0].duration", "0"},
      {"cross-field T2 > T1", param("anti_windup.T2", 10.0), "steps[0].params.anti_windup.T2",
       "10"},
      {"integer 2.5", param("plant.substeps", 2.5), "steps[0].params.plant.substeps", "2.5"},
      {"integer 2^64-1", param("plant.substeps", 18446744073709551615ULL),
       "steps[0].params.plant.substeps", "18446744073709551615"},
      {"integer negative", param("plant.substeps", -1), "steps[0].params.plant.substeps", "-1"},
      {"lesson params", [](json& j) { j["params"]["controller.D"] = -1; }, "params.controller.D",
       "-1"},
      {"run beyond the sample-count limit",
       [](json& j) {
         step0(j)["params"]["simulation.t_end"] = 3600;
         step0(j)["params"]["controller.Ts"] = 1e-5;
       },
       "steps[0].params (simulation.t_end)", "3.6e+08 samples"},
      // unknown fields at every level, format and version
      {"unknown top", [](json& j) { j["extra"] = 1; }, "extra", "an unknown field"},
      {"empty key (lesson_fuzz)", [](json& j) { j[""] = json::object(); }, "\"\"",
       "an unknown field"},
      {"empty key in a step", [](json& j) { step0(j)[""] = 1; }, "steps[0].\"\"",
       "an unknown field"},
      {"unknown step", [](json& j) { step0(j)["extra"] = 1; }, "steps[0].extra",
       "an unknown field"},
      {"unknown view", [](json& j) { step0(j)["views"][0]["zoom"] = 2; }, "steps[0].views[0].zoom",
       "an unknown field"},
      {"unknown annotation", [](json& j) { step0(j)["annotations"][0]["color"] = "red"; },
       "steps[0].annotations[0].color", "an unknown field"},
      {"unknown exercise", exercise("hint", "h"), "steps[0].exercise.hint", "an unknown field"},
      {"format", [](json& j) { j["format"] = "fivebar-params"; }, "format", "fivebar-params"},
      {"version 2", [](json& j) { j["version"] = 2; }, "version", "2"},
      {"version string", [](json& j) { j["version"] = "1"; }, "version", "\"1\""},
      // the check grammar's edges
      {"check empty", check(""), "steps[0].checks[0]", "the end"},
      {"check spaces", check("   "), "steps[0].checks[0]", "the end"},
      {"check awca.", check("awca."), "steps[0].checks[0]", "\"awca.\""},
      {"check no number", check("awca.d_max <"), "steps[0].checks[0]", "the end"},
      {"check furlongs", check("awca.d_max < 1 furlongs"), "steps[0].checks[0]", "furlongs"},
      {"check unit of time for m", check("awca.d_max < 1 s"), "steps[0].checks[0]", "\"s\""},
      {"check metres against seconds", check("awca.d_max < 2 * awca.cycle_time"),
       "steps[0].checks[0]", "cycle_time (in s)"},
      {"check metres against m/s^2", check("awca.d_max > linear.u_peak"), "steps[0].checks[0]",
       "u_peak (in m/s^2)"},
      {"check inverted interval", check("max_overload(awca) in [2, 1]"), "steps[0].checks[0]",
       "[2, 1]"},
      {"check nan", check("max_overload(awca) in [nan, 1]"), "steps[0].checks[0]", "nan"},
      {"check inf", check("max_overload(awca) in [1, inf]"), "steps[0].checks[0]", "inf"},
      {"check 1e999 bound", check("awca.d_max < 1e999"), "steps[0].checks[0]", "1e999"},
      {"check only 1e999", check("1e999"), "steps[0].checks[0]", "1e999"},
      {"check unknown mode", check("warp.d_max < 1"), "steps[0].checks[0]", "warp"},
      {"check unknown metric", check("awca.speed < 1"), "steps[0].checks[0]", "speed"},
      {"check not not", check("not not awca settles"), "steps[0].checks[0]", "\"not\""},
      {"check 1000 nots",
       [](json& j) {
         std::string c;
         for (int i = 0; i < 1000; ++i) c += "not ";
         step0(j)["checks"] = {c + "awca settles"};
       },
       "steps[0].checks[0]", "\"not\""},
      {"check 100 kB number", check("awca.d_max < " + std::string(100000, '9')),
       "steps[0].checks[0]", "99999..."},
      {"check 100 kB identifier", check(std::string(100000, 'a') + " settles"),
       "steps[0].checks[0]", "aaaa..."},
      {"check trailing word", check("awca settles please"), "steps[0].checks[0]", "please"},
      {"check hb view", check("hb.awca.half.limit_cycle"), "steps[0].checks[0]", "half"},
      {"check hb no op", check("hb.awca.full.w"), "steps[0].checks[0]", "the end"},
      {"check margin", check("margins.velocity.foo > 1"), "steps[0].checks[0]", "foo"},
      {"check norm", check("norms.L2 > 1"), "steps[0].checks[0]", "L2"},
      {"check ==", check("awca.d_max == 1"), "steps[0].checks[0]", "== 1"},
      {"check * *", check("awca.d_max < 2 * * awcs.d_max"), "steps[0].checks[0]", "* awcs"},
      {"check hex", check("awca.d_max < 0x10"), "steps[0].checks[0]", "x10"},
      {"check ++1", check("awca.d_max < ++1"), "steps[0].checks[0]", "++1"},
      {"check NUL", check(std::string("awca settles\0x", 14)), "steps[0].checks[0]", "x"},
      // exercises
      {"answer out of range", exercise("answer", 2), "steps[0].exercise.answer", "2"},
      {"answer negative", exercise("answer", -1), "steps[0].exercise.answer", "-1"},
      {"answer 2^64-1", exercise("answer", 18446744073709551615ULL), "steps[0].exercise.answer",
       "18446744073709551615"},
      {"answer 1.0", exercise("answer", 1.0), "steps[0].exercise.answer", "1.0"},
      {"answer string", exercise("answer", "1"), "steps[0].exercise.answer", "\"1\""},
      {"no choices", exercise("choices", json::array()), "steps[0].exercise.choices", "0"},
      {"11 choices", exercise("choices", std::vector<std::string>(11, "x")),
       "steps[0].exercise.choices", "11"},
      {"kind essay", exercise("kind", "essay"), "steps[0].exercise.kind", "essay"},
      {"negative tolerance", numberExercise("tolerance", -0.1), "steps[0].exercise.tolerance",
       "-0.1"},
      {"tolerance string", numberExercise("tolerance", "0.1"), "steps[0].exercise.tolerance",
       "string"},
      {"number with choices", numberExercise("choices", {"a", "b"}), "steps[0].exercise.choices",
       "kind choice"},
      // annotations and views
      {"annotation kind", [](json& j) { step0(j)["annotations"][0]["kind"] = "circle"; },
       "steps[0].annotations[0].kind", "circle"},
      {"annotation plot", [](json& j) { step0(j)["annotations"][0]["plot"] = "bode"; },
       "steps[0].annotations[0].plot", "bode"},
      {"annotation x0 string", [](json& j) { step0(j)["annotations"][0]["x0"] = "0.1"; },
       "steps[0].annotations[0].x0", "string"},
      {"annotation vertical", [](json& j) { step0(j)["annotations"][0]["vertical"] = "yes"; },
       "steps[0].annotations[0].vertical", "yes"},
      {"inverted range",
       [](json& j) {
         step0(j)["views"][0]["x_range"] = {1, -3};
       },
       "steps[0].views[0].x_range", "[1, -3]"},
      {"empty range",
       [](json& j) {
         step0(j)["views"][0]["y_range"] = {1, 1};
       },
       "steps[0].views[0].y_range", "[1, 1]"},
      {"focus", [](json& j) { step0(j)["views"][0]["focus"] = "everything"; },
       "steps[0].views[0].focus", "everything"},
  };
  return c;
}

TEST(LessonHostile, EveryHostileLessonIsRefusedNamingItsField) {
  ASSERT_NO_THROW(parseLesson(base().dump(), "h.json"));
  EXPECT_GE(corpus().size(), 90u);
  for (const Hostile& h : corpus()) {
    json j = base();
    h.edit(j);
    try {
      parseLesson(j.dump(), "h.json");
      ADD_FAILURE() << h.name << ": accepted";
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), h.field) << h.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(h.value), std::string::npos)
          << h.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("h.json"), std::string::npos)
          << h.name << ": " << e.what();
      EXPECT_LT(std::string(e.what()).size(), 2000u) << h.name;
    }
  }
}

/// The field of the refusal of text, or "" when it parses.
std::string refusedField(const std::string& text, std::string* what = nullptr) {
  try {
    parseLesson(text, "h.json");
  } catch (const ParamError& e) {
    if (what) *what = e.what();
    return e.field();
  }
  return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(LessonHostile, RawTextHazards) {
  const std::string good = base().dump();
  std::string what;
  // NaN and Infinity are not JSON; 1e999 is read as infinity and refused by the field.
  EXPECT_EQ(refusedField(replaced(good, "\"x0\":0.1", "\"x0\":NaN")), "h.json");
  EXPECT_EQ(refusedField(replaced(good, "\"x0\":0.1", "\"x0\":Infinity")), "h.json");
  EXPECT_EQ(refusedField(replaced(good, "\"x0\":0.1", "\"x0\":1e999")),
            "steps[0].annotations[0].x0");
  EXPECT_EQ(refusedField(replaced(good, "\"controller.D\":0.5", "\"controller.D\":1e999")),
            "steps[0].params.controller.D");
  EXPECT_EQ(refusedField(replaced(good, "[-3,1]", "[-1e999,1]")), "steps[0].views[0].x_range[0]");
  // Duplicate keys: refused, not "the last one wins".
  EXPECT_EQ(refusedField(replaced(good, "\"title\":\"T\"", "\"title\":\"T\",\"title\":\"U\"")),
            "title");
  EXPECT_EQ(refusedField(
                replaced(good, "\"controller.D\":0.5", "\"controller.D\":0.5,\"controller.D\":-7")),
            "steps[0].params.controller.D");
  // Invalid UTF-8, a lone surrogate, a raw control character: not JSON.
  EXPECT_EQ(refusedField(replaced(good, "\"title\":\"T\"", "\"title\":\"T\xff\xfe\"")), "h.json");
  EXPECT_EQ(refusedField(replaced(good, "\"title\":\"T\"", "\"title\":\"\xc0\xaf\"")), "h.json");
  EXPECT_EQ(refusedField(replaced(good, "\"title\":\"T\"", "\"title\":\"\\ud800\"")), "h.json");
  // A NUL byte anywhere (the JSON reader would stop there and ignore the rest).
  EXPECT_EQ(refusedField(good + std::string(1, '\0') + "garbage", &what), "h.json");
  EXPECT_NE(what.find("NUL byte at offset " + std::to_string(good.size())), std::string::npos)
      << what;
  EXPECT_EQ(refusedField(replaced(good, "\"title\":\"T\"", std::string("\"title\":\"T\0\"", 12))),
            "h.json");
  // An escaped NUL is a character of the title: accepted.
  EXPECT_EQ(refusedField(replaced(good, "\"title\":\"T\"", "\"title\":\"T\\u0000X\"")), "");
  // Truncated, empty, trailing garbage, not an object.
  for (const std::string& t :
       {good.substr(0, good.size() / 2), std::string(), std::string(" \n"), good + " {}",
        std::string("[") + good + "]", std::string("\"x\""), "// c\n" + good})
    EXPECT_NE(refusedField(t), "") << t.substr(0, 40);
  // Deep nesting: refused at 64 levels, in constant stack.
  EXPECT_NE(refusedField(std::string(100000, '[') + std::string(100000, ']'), &what), "");
  EXPECT_NE(what.find("at most 64"), std::string::npos) << what.substr(0, 300);
  EXPECT_NE(refusedField(std::string(900000, '['), &what), "");
  EXPECT_NE(refusedField(
                replaced(good, "\"controller.D\":0.5",
                         "\"controller.D\":" + std::string(50000, '[') + std::string(50000, ']'))),
            "");
  // Too large: refused before parsing.
  EXPECT_EQ(refusedField(std::string(kMaxLessonBytes + 1, ' '), &what), "h.json");
  EXPECT_NE(what.find("1 MiB"), std::string::npos) << what;
}

TEST(LessonHostile, RichTextLoadsNoFileOrUrl) {
  // Qt's rich text would load these when the studio shows the step: /dev/zero never ends.
  const auto textRefused = [](const std::string& where, const std::string& text) {
    json j = base();
    if (where == "summary")
      j["summary"] = text;
    else if (where == "question")
      step0(j)["exercise"]["question"] = text;
    else
      step0(j)["text"] = text;
    std::string what;
    const std::string f = refusedField(j.dump(), &what);
    return f.empty() ? f : f + " | " + what;
  };
  EXPECT_EQ(textRefused("text", "<p>a <img src=\"/dev/zero\"> b</p>").substr(0, 30),
            "steps[0].text | steps[0].text:");
  EXPECT_NE(textRefused("text", "<img src='/dev/zero'>").find("\"src='/dev/zero\""),
            std::string::npos);
  EXPECT_NE(textRefused("text", "<IMG SRC = file:///etc/passwd>"), "");
  EXPECT_NE(textRefused("text", "<p style=\"background-image: url( /home/x.png )\">x</p>"), "");
  EXPECT_NE(textRefused("text", "<table background=\"https://example.org/a.png\">"), "");
  EXPECT_EQ(textRefused("summary", "<img src=\"x.png\">").rfind("summary |", 0), 0u);
  EXPECT_EQ(textRefused("question", "<img src=\"x.png\">").rfind("steps[0].exercise.question", 0),
            0u);
  // Inline images and prose that merely says the words are fine.
  EXPECT_EQ(textRefused("text", "<img src=\"data:image/svg+xml;base64,PHN2Zy8+\">"), "");
  EXPECT_EQ(textRefused("text", "the src of the signal, a background, url, srcs=1, mysrc=2"), "");
}

TEST(LessonHostile, LargeButBoundedLessonsParse) {
  json j = base();
  step0(j)["text"] = std::string(kMaxLessonBytes - 2000, 'x');
  EXPECT_EQ(refusedField(j.dump()), "");
  j = base();
  step0(j)["annotations"] = json::array();
  for (int i = 0; i < 20000; ++i)
    step0(j)["annotations"].push_back({{"plot", "workspace"}, {"kind", "arrow"}});
  EXPECT_EQ(refusedField(j.dump()), "");
  j = base();
  for (int i = 0; i < 60000; ++i) step0(j)["params"]["k" + std::to_string(i)] = 1;
  EXPECT_EQ(refusedField(j.dump()), "steps[0].params.k0");
}

TEST(LessonHostile, FilesThatAreNotRegularAreRefusedUnread) {
  fivebar::robustness::Scratch s;
  const auto refused = [](const std::string& path) {
    try {
      readLessonFile(path);
    } catch (const ParamError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refused("/dev/zero").find("a character device"), std::string::npos);
  EXPECT_NE(refused("/dev/urandom").find("a character device"), std::string::npos);
  EXPECT_NE(refused(s.dir().string()).find("a directory"), std::string::npos);
  const std::string fifo = (s / "fifo.json").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(refused(fifo).find("a FIFO"), std::string::npos);  // not opened for a writer
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_NE(refused((s / "missing.json").string()).find("cannot open it"), std::string::npos);
  s.write("ten.json", std::string(10 << 20, ' '));
  EXPECT_NE(refused((s / "ten.json").string()).find("10485760 bytes"), std::string::npos);
}

// ---- the engine budget ----

json expensive(json params, std::vector<std::string> checks) {
  json j = base();
  step0(j)["params"] = std::move(params);
  step0(j)["checks"] = std::move(checks);
  return j;
}

TEST(LessonHostile, ChecksBeyondTheEngineBudgetAreRefusedNamingTheStep) {
  // Bullet with 1000 sub-steps per sample for an hour, every mode's overload map: weeks of engine.
  std::vector<std::string> all;
  for (const char* m : {"linear", "saturated", "awcs", "awca", "clamping", "backcalc", "vector"}) {
    all.push_back(std::string("max_overload(") + m + ") in [0, 4]");
    all.push_back(std::string(m) + ".d_max < 1");
  }
  std::string what;
  EXPECT_EQ(refusedField(expensive({{"plant.type", "bullet"},
                                    {"plant.substeps", 1000},
                                    {"simulation.t_end", 3600},
                                    {"scenario.speed_factor", 100}},
                                   all)
                             .dump(),
                         &what),
            "steps[0].checks");
  EXPECT_NE(what.find("at most 6e+08 units"), std::string::npos) << what;
  // One moderate step is fine (6e8 / 1.56e7: 38 of them); 64 add up, refused at steps[38].
  json j = expensive({{"plant.type", "model"}, {"simulation.t_end", 100}},
                     {"max_overload(awca) in [0, 4]", "awca.d_max < 1"});
  const Lesson one = parseLesson(j.dump(), "h.json");
  const double w = stepCheckWork(lessonBaseSet(), one, 0);
  EXPECT_EQ(w, 13 * 400001 * 3.0);  // 1 + 12 runs (overload) of 400001 samples at 3 units
  EXPECT_LT(w, kMaxLessonWork / 10);
  for (int i = 0; i < 63; ++i) j["steps"].push_back(j["steps"][0]);
  EXPECT_EQ(refusedField(j.dump(), &what), "steps[38].checks") << what;
  // A max_overload run at speed factor 0.25 beyond the sample-count limit: refused at load time.
  EXPECT_EQ(refusedField(expensive({{"governor.enabled", true},
                                    {"governor.sdot_min", 0.01},
                                    {"controller.Ts", 1e-5}},
                                   {"max_overload(awca) in [0, 4]"})
                             .dump(),
                         &what)
                .rfind("steps[0]", 0),
            0u)
      << what;
}

TEST(LessonHostile, BuiltinLessonsAreWellWithinTheBudget) {
  for (const Lesson& l : builtinLessons()) {
    double w = 0;
    for (std::size_t i = 0; i < l.steps.size(); ++i)
      w += stepCheckWork(lessonBaseSet(), l, static_cast<int>(i));
    EXPECT_LT(w, kMaxLessonWork / 20) << l.id;
  }
}

TEST(LessonHostile, PrintableTextEscapesTerminalControls) {
  EXPECT_EQ(toPrintableText("a\x1b[2Jb\a"), "a\\x1B[2Jb\\x07");
  EXPECT_EQ(toPrintableText("\xc2\x9b"
                            "31m"),
            "\\u009B31m");  // C1 CSI
  EXPECT_EQ(toPrintableText("x\ny\tz"), "x\\x0Ay\\x09z");
  EXPECT_EQ(toPrintableText("x\ny", true), "x\ny");
  EXPECT_EQ(toPrintableText("û ≈ 5.2 u\xff"), "û ≈ 5.2 u\xef\xbf\xbd");
  EXPECT_EQ(toPrintableText(std::string("a\0b", 3)), "a\\x00b");
}

// ---- the command line ----

using fivebar::lesson_test::Result;

Result fivebarCli(const fivebar::robustness::Scratch& s, const std::string& args) {
  return fivebar::lesson_test::cli(s, args);
}

TEST(LessonHostileCli, ExitCodesAndNoTerminalEscapes) {
  fivebar::robustness::Scratch s;
  json j = base();
  j["title"] = "\x1b]0;pwned\x07\x1b[2JT";
  s.write("esc.json", j.dump());
  for (const char* sub : {"check", "show"}) {
    const Result r = fivebarCli(s, std::string("lesson ") + sub + " esc.json");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << sub;
    EXPECT_NE(r.out.find("\\x1B]0;pwned\\x07"), std::string::npos) << r.out;
  }
  const Result shown = fivebarCli(s, "lesson show esc.json --json");
  ASSERT_EQ(shown.code, 0) << shown.err;
  EXPECT_EQ(json::parse(shown.out)["title"], j["title"]);  // JSON escapes it itself
  // A refusal echoing a check with control characters does not pass them on either.
  j = base();
  step0(j)["checks"] = {"awca settles \x1b[2J"};
  s.write("esc2.json", j.dump());
  const Result bad = fivebarCli(s, "lesson check esc2.json");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err.find('\x1b'), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("steps[0].checks[0]"), std::string::npos) << bad.err;
  // A NUL after the lesson, a FIFO, a directory: exit 2, at once.
  s.write("nul.json", base().dump() + std::string(1, '\0') + "{");
  EXPECT_EQ(fivebarCli(s, "lesson check nul.json").code, 2);
  ASSERT_EQ(::mkfifo((s / "fifo.json").string().c_str(), 0600), 0);
  EXPECT_EQ(fivebarCli(s, "lesson check fifo.json").code, 2);
  EXPECT_EQ(fivebarCli(s, "lesson show . --json").code, 2);
  // The budget is reported.
  s.write("ok.json", base().dump());
  const Result ok = fivebarCli(s, "lesson check ok.json");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.out.find("estimated engine work "), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find(" of at most 6e+08 units"), std::string::npos) << ok.out;
}

}  // namespace
