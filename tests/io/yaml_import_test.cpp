// The ROS 2 parameter file's reader (yaml-cpp): YAML as people write it, strict ROS-like typing,
// errors naming the field and the line, bounds on nesting and on the size of a value.
#include <pthread.h>

#include <algorithm>
#include <functional>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "core/common/error.hpp"
#include "core/io/export.hpp"
#include "core/params/param_json.hpp"

namespace fivebar {
namespace {

using nlohmann::json;

/// The ParamError of importing `text` (fails the test when none is thrown).
ParamError importError(const std::string& text) {
  try {
    importParams(text, "yaml");
  } catch (const ParamError& e) {
    return e;
  }
  ADD_FAILURE() << "imported without error:\n" << text.substr(0, 2000);
  return ParamError("", "", "");
}

std::string replaceOnce(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "no \"" << from << "\" in the text";
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

/// 1-based line of the first occurrence of `what` in `text`.
int lineOf(const std::string& text, const std::string& what) {
  const auto at = text.find(what);
  EXPECT_NE(at, std::string::npos) << what;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// The parameters section of a file: its header line plus the given lines.
std::string file(const std::string& body) {
  return "fivebar_controller:\n  ros__parameters:\n" + body;
}

TEST(YamlImport, HandWrittenFileImportsToTheExportedSet) {
  ParamSet p;
  p.anti_windup.mode = AwMode::Awcs;
  p.controller.discretization = Discretization::BackwardEuler;
  p.saturation.u_max = {22.5, 30.0};
  const std::string exported = exportParams(p, "yaml");
  // As a person would write it: unquoted strings, comments, single quotes, block sequences.
  std::string y = std::regex_replace(exported, std::regex("\"([a-z_]+)\""), "$1");
  ASSERT_NE(y, exported);
  ASSERT_TRUE(contains(y, "      mode: awcs\n")) << y;
  y = replaceOnce(y, "      u_max: [22.5, 30.0]  # m/s^2\n",
                  "      # the acceleration bound of each axis\n"
                  "      u_max:\n"
                  "        - 22.5   # x\n"
                  "        - 30.0\n");
  y = replaceOnce(y, "      discretization: backward_euler\n",
                  "      discretization: 'backward_euler'  # quoted or not\n");
  y = replaceOnce(y, "fivebar_controller:\n", "---\n/**:   # any node\n");
  const ParamSet q = importParams(y, "yaml");
  EXPECT_EQ(canonicalText(q), canonicalText(p));
  EXPECT_EQ(paramsHash(q), paramsHash(p));
  EXPECT_EQ(exportParams(q, "yaml"), exported);
}

TEST(YamlImport, UnquotedStringsCommentsAndFlowSequences) {
  const std::string y = file(
      "    # edited by hand\n"
      "    anti_windup: {mode: awca, T1: 8.0e-3}\n"
      "    controller:\n"
      "      discretization: tustin   # Tustin\n"
      "      Ts: 2.0e-4\n"
      "      velocity_feedforward: False\n"
      "    saturation:\n"
      "      u_max: [ 20, 25.5 ]   # integers are numbers too\n");
  const ParamSet p = importParams(y, "yaml");
  EXPECT_EQ(p.anti_windup.mode, AwMode::Awca);
  EXPECT_EQ(p.anti_windup.T1, 8e-3);
  EXPECT_EQ(p.controller.discretization, Discretization::Tustin);
  EXPECT_EQ(p.controller.Ts, 2e-4);
  EXPECT_FALSE(p.controller.velocity_feedforward);
  EXPECT_EQ(p.saturation.u_max[0], 20.0);
  EXPECT_EQ(p.saturation.u_max[1], 25.5);
}

TEST(YamlImport, TypesAreStrictAndRosLike) {
  const json t = treeFromYaml(
      file("    a: 25\n    b: 25.0\n    c: \"25\"\n    d: true\n    e: 'true'\n    f: fast\n"
           "    g: -1.5e-3\n    h: +7\n    i: 0x10\n    j: |\n      two\n      lines\n"));
  EXPECT_TRUE(t.at("a").is_number_integer());
  EXPECT_EQ(t.at("a"), 25);
  EXPECT_TRUE(t.at("b").is_number_float());
  EXPECT_EQ(t.at("c"), "25");
  EXPECT_EQ(t.at("d"), true);
  EXPECT_EQ(t.at("e"), "true");
  EXPECT_EQ(t.at("f"), "fast");
  EXPECT_EQ(t.at("g"), -1.5e-3);
  EXPECT_EQ(t.at("h"), 7);
  EXPECT_EQ(t.at("i"), "0x10") << "decimal integers only";
  EXPECT_EQ(t.at("j"), "two\nlines\n");
}

TEST(YamlImport, DuplicateKeysAreRefusedNamingTheLine) {
  const std::string y = exportParams(ParamSet{}, "yaml");
  const std::string ts = "      Ts: 0.00025  # s\n";
  const std::string dup = replaceOnce(y, ts, ts + "      extra: 0.002\n      Ts: 0.1\n");
  const ParamError e = importError(dup);
  EXPECT_EQ(e.field(), "controller.Ts");
  EXPECT_EQ(e.bound(), "one entry per key");
  const int second = lineOf(dup, "      Ts: 0.1\n");
  const int first = lineOf(dup, ts);
  EXPECT_TRUE(contains(e.what(), "line " + std::to_string(second))) << e.what();
  EXPECT_TRUE(contains(e.what(), "first on line " + std::to_string(first))) << e.what();
  // In a flow map too, and for a map-valued key.
  EXPECT_EQ(importError(file("    controller: {Ts: 1.0e-4, Ts: 2.0e-4}\n")).field(),
            "controller.Ts");
  EXPECT_EQ(
      importError(file("    plant:\n      substeps: 2\n    plant:\n      substeps: 3\n")).field(),
      "plant");
}

TEST(YamlImport, WrongTypesNameTheFieldAndTheLine) {
  const std::string y = exportParams(ParamSet{}, "yaml");
  const std::string ts = "      Ts: 0.00025  # s\n";
  const int line = lineOf(y, ts);
  const auto check = [&](const std::string& text, const std::string& field, int at = 0) {
    const ParamError e = importError(text);
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_TRUE(contains(e.what(), "line " + std::to_string(line + at))) << e.what();
  };
  check(replaceOnce(y, ts, "      Ts: .NaN\n"), "controller.Ts");
  check(replaceOnce(y, ts, "      Ts: .inf\n"), "controller.Ts");
  check(replaceOnce(y, ts, "      Ts: 1e999\n"), "controller.Ts");
  check(replaceOnce(y, ts, "      Ts: -1e999\n"), "controller.Ts");
  check(replaceOnce(y, ts, "      Ts: 99999999999999999999\n"), "controller.Ts");
  check(replaceOnce(y, ts, "      Ts:\n"), "controller.Ts");  // null: no value
  check(replaceOnce(y, ts, "      Ts: ~\n"), "controller.Ts");
  check(replaceOnce(y, ts, "      Ts: !!float 1\n"), "controller.Ts");
  check(replaceOnce(y, ts, "      Ts: [0.1, {a: 1}]\n"), "controller.Ts[1]");
  // The line is the offending element's.
  check(replaceOnce(y, ts, "      Ts:\n        - 0.1\n        - [1]\n"), "controller.Ts[1]", 2);
  // Strings where numbers belong: the validation refuses them, as for json.
  EXPECT_EQ(importError(replaceOnce(y, ts, "      Ts: fast\n")).field(), "controller.Ts");
  EXPECT_EQ(importError(replaceOnce(y, ts, "      Ts: '0.00025'\n")).field(), "controller.Ts");
  EXPECT_EQ(importError(replaceOnce(y, "      substeps: 1\n", "      substeps: yes\n")).field(),
            "plant.substeps");
}

TEST(YamlImport, SyntaxErrorsNameTheLineAndColumn) {
  const std::string y = exportParams(ParamSet{}, "yaml");
  const std::string ts = "      Ts: 0.00025  # s\n";
  const std::string bad = replaceOnce(y, ts, "\tTs: 0.00025\n");
  const ParamError e = importError(bad);
  EXPECT_EQ(e.field().rfind("yaml line " + std::to_string(lineOf(bad, "\tTs")) + ", column ", 0),
            0u)
      << e.what();
  EXPECT_EQ(e.bound(), "valid YAML");
  // Inside an unclosed flow sequence: that parameter is named.
  const ParamError f =
      importError(file("    saturation:\n      u_max: [1.0, 2.0\n      mode: torque\n"));
  EXPECT_EQ(f.field(), "saturation.u_max") << f.what();
  EXPECT_TRUE(contains(f.what(), "line 5, column ")) << f.what();
  EXPECT_EQ(importError(file("    a: {b: 1\n")).field().rfind("a", 0), 0u);
  EXPECT_EQ(importError(file("    a: 1\n     b: 2\n")).field().rfind("yaml line 4, column ", 0),
            0u);
}

TEST(YamlImport, DocumentsAnchorsAndStructure) {
  const std::string y = exportParams(ParamSet{}, "yaml");
  EXPECT_EQ(importError(y + "---\nother: 1\n").field(),
            "yaml line " + std::to_string(lineOf(y + "---\n", "---\n") + 0));
  EXPECT_EQ(importError(file("    controller: &c {Ts: 1.0e-4}\n    plant: *c\n")).field(),
            "yaml line 3");
  EXPECT_EQ(importError(file("    controller:\n      Ts: &t 1.0e-4\n")).field(), "yaml line 4");
  EXPECT_EQ(importError("").field(), "yaml");
  EXPECT_EQ(importError("# nothing but a comment\n").field(), "yaml");
  EXPECT_EQ(importError("- a\n- b\n").field(), "yaml line 1");
  EXPECT_EQ(importError("node: 1\n").field(), "yaml line 1");
  EXPECT_EQ(importError("node:\n  params:\n    a: 1\n").field(), "yaml line 2");
  EXPECT_EQ(importError("node:\n  ros__parameters: [1]\n").field(), "yaml line 2");
  EXPECT_EQ(importError(y + "other_node:\n  ros__parameters: {}\n").field(),
            "yaml line " + std::to_string(lineOf(y + "other_node:", "other_node:")));
  EXPECT_EQ(importError(file("    ? [a]\n    : 1\n")).field().rfind("yaml line ", 0), 0u);
  // ros__parameters with nothing below: the defaults.
  EXPECT_EQ(canonicalText(importParams("n:\n  ros__parameters:\n", "yaml")),
            canonicalText(ParamSet{}));
}

/// Runs f on a thread with a small stack, so that a recursion on the input's depth would crash.
void onSmallStack(const std::function<void()>& f) {
  pthread_attr_t attr;
  ASSERT_EQ(pthread_attr_init(&attr), 0);
  ASSERT_EQ(pthread_attr_setstacksize(&attr, 1 << 20), 0);
  pthread_t t;
  auto run = [](void* arg) -> void* {
    (*static_cast<const std::function<void()>*>(arg))();
    return nullptr;
  };
  ASSERT_EQ(pthread_create(&t, &attr, run, const_cast<std::function<void()>*>(&f)), 0);
  pthread_join(t, nullptr);
  pthread_attr_destroy(&attr);
}

TEST(YamlImport, DeepNestingIsRefusedWithoutCrashing) {
  // Nested sequences are refused at the second level (ROS 2 arrays hold scalars), nested maps
  // at the 65th.
  const auto refused = [](const std::string& text, const std::string& why = "at most 64") {
    std::string bound;
    onSmallStack([&] {
      try {
        treeFromYaml(text);
      } catch (const ParamError& e) {
        bound = e.bound();
      }
    });
    EXPECT_TRUE(contains(bound, why)) << bound;
  };
  const std::string scalars = "a scalar (a ROS 2 array holds scalars)";
  const size_t n = 100000;
  // Flow collections deeper than 64 are refused by the lexical pass before yaml-cpp scans them.
  refused(file("    a: " + std::string(n, '[') + "\n"));
  refused(file("    a: " + std::string(n, '[') + std::string(n, ']') + "\n"));
  refused(file("    a: [" + std::string(n, '[') + "\n"));
  std::string braces;
  for (size_t i = 0; i < n; ++i) braces += "{a: ";
  refused(file("    a: " + braces + "\n"));
  std::string dashes;
  for (size_t i = 0; i < n; ++i) dashes += "- ";
  refused(file("    a:\n      " + dashes + "1\n"), scalars);
  std::string keys;  // maps as keys
  for (size_t i = 0; i < n; ++i) keys += "? ";
  refused(file("    " + keys + "1\n"), "a scalar key");
  std::string block;
  for (size_t i = 0; i < 200; ++i) block += std::string(4 + 2 * i, ' ') + "k:\n";
  refused(file(block + std::string(4 + 2 * 200, ' ') + "v: 1\n"));
  // 64 levels in all (the file's map, the node's, ros__parameters' and 61 below) are accepted.
  std::string ok;
  for (size_t i = 0; i < 61; ++i) ok += "{k: ";
  EXPECT_NO_THROW(treeFromYaml(file("    a: " + ok + "1" + std::string(61, '}') + "\n")));
  EXPECT_THROW(treeFromYaml(file("    a: {k: " + ok + "1" + std::string(62, '}') + "\n")),
               ParamError);
}

TEST(YamlImport, DeepFlowIsRefusedBeforeYamlCppScansIt) {
  // yaml-cpp tokenizes a whole flow collection before its first event: 8 million '[' (the
  // reader's 16 MiB) took minutes and gigabytes there. The lexical pass refuses them at the
  // 65th, naming line and column; closings inside quoted scalars do not hide openings.
  const auto bound = [](const std::string& text) {
    try {
      treeFromYaml(text);
    } catch (const ParamError& e) {
      return std::string(e.field()) + " | " + e.bound();
    }
    return std::string("accepted");
  };
  const std::string head = "    a: ";
  const size_t n = kMaxYamlBytes - file(head + "\n").size();
  const std::string deep = bound(file(head + std::string(n, '[') + "\n"));
  EXPECT_TRUE(contains(deep, "at most 64 maps and sequences")) << deep;
  EXPECT_TRUE(contains(deep, "column " + std::to_string(head.size() + 65))) << deep;
  std::string quoted, single, tagged;
  for (int i = 0; i < 100; ++i) {
    quoted += "[ \"]}\", ";
    single += "['a]''}', ";
    tagged += "[ !!str \"]\", ";
  }
  for (const std::string& t : {quoted, single, tagged}) {
    const std::string why = bound(file(head + t + "1\n"));
    EXPECT_TRUE(contains(why, "at most 64 maps and sequences")) << why.substr(0, 200);
  }
  // A longer text is refused unparsed.
  const std::string longer = bound(file(head + std::string(n + 1, '[') + "\n"));
  EXPECT_TRUE(contains(longer, "at most 2 MiB (2097152 bytes) of YAML")) << longer;
  // Brackets in comments and quoted scalars, and many shallow collections, are no nesting.
  std::string shallow = "    a: [";
  for (int i = 0; i < 1000; ++i) shallow += "[1, 2], ";
  shallow += "[3, 4]]\n";
  EXPECT_FALSE(contains(bound(file(shallow)), "nesting")) << bound(file(shallow)).substr(0, 200);
  const std::string comment =
      "    # " + std::string(100, '[') + "\n    b: \"" + std::string(100, ']') + "\" # it's\n";
  EXPECT_FALSE(contains(bound(file(comment)), "nesting")) << bound(file(comment));
}

TEST(YamlImport, AHugeValueIsNotEchoed) {
  const std::string huge(1 << 20, 'x');
  const std::string big(100000, 'x');
  for (const std::string& v : {huge, "\"" + huge + "\"", "[" + big + "]"}) {
    const ParamError e = importError(file("    anti_windup:\n      mode: " + v + "\n"));
    EXPECT_EQ(e.field().rfind("anti_windup.mode", 0), 0u) << e.field();
    EXPECT_TRUE(contains(e.bound(), "4096")) << e.bound();
    EXPECT_LT(std::string(e.what()).size(), 300u);
  }
  // A key: yaml-cpp refuses an implicit key over 1024 characters itself.
  const ParamError k = importError(file("    anti_windup:\n      " + big + ": 1\n"));
  EXPECT_LT(std::string(k.what()).size(), 300u);
  EXPECT_LT(k.field().size(), 100u);
  // A long quoted key (yaml-cpp's limit is for implicit ones), as the fuzzer wrote one: refused
  // as a key, not carried into the field name of a later refusal (a 2 000-byte message).
  for (const std::string& key : {std::string(200, 'k'), std::string(1000, 'k')}) {
    const ParamError q = importError(file("    anti_windup:\n      \"" + key + "\":\n"));
    EXPECT_TRUE(contains(q.bound(), "a key of at most 128 bytes")) << q.bound();
    EXPECT_LT(std::string(q.what()).size(), 300u) << q.what();
  }
}

// A type or bound error found after parsing names the line the field is written on, also for
// the ROS 2 shape's flattened arrays (robot.masses[1].m is written as robot.masses.m[1]).
TEST(YamlImport, ErrorsAfterParsingNameTheLine) {
  const std::string y = exportParams(ParamSet{}, "yaml");
  const auto lineOf = [&](const std::string& needle) {
    const size_t at = y.find(needle);
    return 1 + std::count(y.begin(), y.begin() + static_cast<long>(at), '\n');
  };
  const std::string ts = "      Ts: 0.00025";
  ASSERT_NE(y.find(ts), std::string::npos);
  std::string bad = y;
  bad.replace(bad.find(ts), ts.size(), "      Ts: fast");
  ParamError e = importError(bad);
  EXPECT_EQ(e.field(), "controller.Ts");
  EXPECT_NE(std::string(e.what()).find("yaml line " + std::to_string(lineOf(ts))),
            std::string::npos)
      << e.what();
  // A bound: T2 >= T1.
  const std::string t2 = "      T2: 0.00175";
  ASSERT_NE(y.find(t2), std::string::npos);
  bad = y;
  bad.replace(bad.find(t2), t2.size(), "      T2: 0.5");
  e = importError(bad);
  EXPECT_EQ(e.field(), "anti_windup.T2");
  EXPECT_NE(std::string(e.what()).find("yaml line " + std::to_string(lineOf(t2))),
            std::string::npos)
      << e.what();
  // A flattened array: the masses' m.
  const size_t m = y.find("        m: [0.2,");
  ASSERT_NE(m, std::string::npos);
  bad = y;
  bad.replace(m, std::string("        m: [0.2,").size(), "        m: [-1.0,");
  e = importError(bad);
  EXPECT_EQ(e.field(), "robot.masses[0].m");
  EXPECT_NE(std::string(e.what()).find("yaml line " + std::to_string(lineOf("        m: ["))),
            std::string::npos)
      << e.what();
}

}  // namespace
}  // namespace fivebar
