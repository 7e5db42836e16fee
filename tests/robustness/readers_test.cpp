// Robustness of the readers (issue #13, "Readers"): every file the command line tool reads
// (--params, scenario.file, import --in) is refused with exit 2 and a message naming the file,
// the field and the bound when it is not a regular file of at most 16 MiB, nests deeper than
// 64, repeats a key, or holds a value outside the physics' bounds; never a signal, a hang or a
// memory blow-up. Inputs are generated; each run is bounded in time and memory.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include "core/common/utf8.hpp"
#include "tests/robustness/robustness_support.hpp"

namespace {

using fivebar::robustness::nested;
using fivebar::robustness::RunLimits;
using fivebar::robustness::RunResult;
using fivebar::robustness::Scratch;

/// Bounds for one bad-input run: a hang fails in seconds, a blow-up hits the memory limit.
RunLimits bounded() {
  RunLimits l;
  l.timeoutSeconds = 20;
  l.memoryLimitMiB = 1024;
  return l;
}

/// A clean refusal: exit 2, no signal, no timeout, every `words` in stderr, a short message.
void expectRefused(const RunResult& r, const std::vector<std::string>& words) {
  ASSERT_FALSE(r.timedOut) << r.describe();
  ASSERT_EQ(r.signal, 0) << r.describe() << "\n" << r.err.substr(0, 2000);
  EXPECT_EQ(r.code, 2) << r.describe() << "\n" << r.err.substr(0, 2000);
  for (const std::string& w : words)
    EXPECT_NE(r.err.find(w), std::string::npos)
        << "stderr lacks \"" << w << "\": " << r.err.substr(0, 2000);
  EXPECT_LT(r.errBytes, 2048u) << "a refusal is one bounded line";
  EXPECT_LT(r.peakRssKiB, 512 * 1024) << "peak RSS " << r.peakRssKiB << " KiB";
}

const std::string kParams = "params --params ";

TEST(RobustReaders, DeepJsonArraysAreRefusedNamingTheDepth) {
  Scratch s;
  s.write("deep.json", nested(100000, "[", "]"));
  s.write("open.json", nested(100000, "[", ""));
  expectRefused(s.run(Scratch::cli(kParams + "deep.json"), bounded()),
                {"deep.json", "nesting of at most 64", "line 1, column 65"});
  expectRefused(s.run(Scratch::cli(kParams + "open.json"), bounded()),
                {"open.json", "nesting of at most 64"});
}

TEST(RobustReaders, DeepJsonObjectsAreRefusedNamingTheField) {
  Scratch s;
  s.write("deep.json", "{\"controller\": " + nested(100000, "{\"a\": ", "}", "1") + "}");
  expectRefused(s.run(Scratch::cli("run --params deep.json"), bounded()),
                {"deep.json", "controller.a.a.a", "nesting of at most 64"});
  // Also as a scenario file and through import --format json.
  s.write("scn.json", nested(100000, "[", "]"));
  s.write("p.json", R"({"scenario": {"file": "scn.json"}})");
  expectRefused(s.run(Scratch::cli("run --params p.json"), bounded()),
                {"scn.json", "nesting of at most 64"});
  expectRefused(s.run(Scratch::cli("import --format json --in scn.json"), bounded()),
                {"nesting of at most 64"});
}

TEST(RobustReaders, DeepYamlIsRefusedNamingTheDepth) {
  Scratch s;
  const std::string head = "fivebar_controller:\n  ros__parameters:\n    controller:\n      D: ";
  s.write("seq.yaml", head + nested(100000, "[", "]") + "\n");
  s.write("map.yaml", head + nested(100000, "{a: ", "}", "1") + "\n");
  s.write("open.yaml", head + nested(100000, "[", "") + "\n");
  std::string block = "fivebar_controller:\n  ros__parameters:\n";
  for (int i = 0; i < 200; ++i) block += std::string(4 + 2 * i, ' ') + "k:\n";
  block += std::string(4 + 2 * 200, ' ') + "k: 1\n";
  s.write("block.yaml", block);
  // 2 million '[' fill the YAML reader's 2 MiB: refused as quickly as the others (yaml-cpp's
  // scanner takes seconds and gigabytes on a deep or long flow collection before its first
  // event); a longer YAML file, such as 16 MiB of `[1, 1, ...`, is refused by its size unread.
  s.write("huge.yaml", head + std::string((2u << 20) - head.size() - 1, '[') + "\n");
  std::string wide = head + "[";
  while (wide.size() < (16u << 20) - 8) wide += "1, ";
  s.write("wide.yaml", wide + "1]\n");
  expectRefused(s.run(Scratch::cli("import --format yaml --in wide.yaml"), bounded()),
                {"wide.yaml", "at most 2 MiB (2097152 bytes)"});
  // Flow collections are refused at the 65th level, before yaml-cpp scans them; block maps
  // nest up to the bound.
  for (const char* f : {"seq.yaml", "open.yaml", "huge.yaml"})
    expectRefused(s.run(Scratch::cli(std::string("import --in ") + f), bounded()),
                  {f, "yaml line 4, column 74", "a nesting of at most 64 maps and sequences"});
  for (const char* f : {"map.yaml", "block.yaml"})
    expectRefused(s.run(Scratch::cli(std::string("import --in ") + f), bounded()),
                  {f, "a nesting of at most 64 maps and sequences"});
}

TEST(RobustReaders, YamlAliasesAndHugeScalarsAreRefusedBriefly) {
  Scratch s;
  std::string laughs = "a: &a [\"lol\"]\n";
  for (char c = 'b'; c <= 'j'; ++c)
    laughs += std::string(1, c) + ": &" + c + " [*" + static_cast<char>(c - 1) + ", *" +
              static_cast<char>(c - 1) + "]\n";
  s.write("laughs.yaml", laughs);
  expectRefused(s.run(Scratch::cli("import --in laughs.yaml"), bounded()), {"anchor"});
  // A 1 MiB value (YAML files hold at most 2 MiB) is refused without being echoed.
  s.write("big.yaml",
          "fivebar_controller:\n  ros__parameters:\n    controller:\n      "
          "discretization: \"" +
              std::string(1 << 20, 'x') + "\"\n");
  expectRefused(s.run(Scratch::cli("import --in big.yaml"), bounded()),
                {"controller.discretization", "at most 4096 bytes"});
  s.write("bigkey.json", "{\"" + std::string(10 << 20, 'k') + "\": 1}");
  expectRefused(s.run(Scratch::cli(kParams + "bigkey.json"), bounded()), {"unknown field"});
}

TEST(RobustReaders, YamlBytesThatAreNotUtf8AreRefusedAsBadInput) {
  // Found by yaml_import_fuzz: a mass name of other bytes failed later, in the canonical JSON
  // (exit 1); it is bad input, named where it is written.
  Scratch s;
  s.write("latin1.yaml",
          "fivebar_controller:\n  ros__parameters:\n    robot:\n      masses:\n"
          "        name: [\"caf\xe9\"]\n");
  expectRefused(s.run(Scratch::cli("import --in latin1.yaml"), bounded()),
                {"robot.masses.name[0]", "valid UTF-8", "latin1.yaml"});
}

TEST(RobustReaders, AFifoNeverBlocks) {
  Scratch s;
  ASSERT_EQ(::mkfifo((s / "fifo").c_str(), 0600), 0);
  // Nobody writes into the FIFO: a reader that opens it blocking would hang until the timeout.
  expectRefused(s.run(Scratch::cli(kParams + "fifo"), bounded()), {"fifo", "is a FIFO"});
  s.write("p.json", R"({"scenario": {"file": "fifo"}})");
  expectRefused(s.run(Scratch::cli("run --params p.json"), bounded()), {"fifo", "is a FIFO"});
  expectRefused(s.run(Scratch::cli("run --scenario fifo"), bounded()), {"fifo", "is a FIFO"});
  expectRefused(s.run(Scratch::cli("import --in fifo"), bounded()), {"fifo", "is a FIFO"});
}

TEST(RobustReaders, DevicesAndDirectoriesAreRefusedByKind) {
  Scratch s;
  expectRefused(s.run(Scratch::cli(kParams + "/dev/zero"), bounded()),
                {"/dev/zero", "is a character device"});
  expectRefused(s.run(Scratch::cli("import --in /dev/zero"), bounded()),
                {"/dev/zero", "is a character device"});
  expectRefused(s.run(Scratch::cli(kParams + "."), bounded()), {"is a directory"});
  expectRefused(s.run(Scratch::cli("run --scenario ."), bounded()), {"is a directory"});
  expectRefused(s.run(Scratch::cli(kParams + "missing.json"), bounded()),
                {"missing.json", "No such file or directory"});
}

TEST(RobustReaders, AFileOverSixteenMiBIsRefusedBeforeReading) {
  Scratch s;
  s.write("big.json", std::string((17 << 20), ' ') + "{}");
  RunLimits l = bounded();
  l.memoryLimitMiB = 256;  // reading it whole and parsing would not fit
  const RunResult r = s.run(Scratch::cli(kParams + "big.json"), l);
  expectRefused(r, {"big.json", "at most 16 MiB (16777216 bytes)", "17825794 bytes"});
  EXPECT_LT(r.peakRssKiB, 64 * 1024) << "refused before reading";
  // YAML is bounded tighter (2 MiB, core/io/export.hpp kMaxYamlBytes), also before reading.
  s.write("big.yaml", std::string((17 << 20), '#'));
  expectRefused(s.run(Scratch::cli("import --in big.yaml"), l), {"at most 2 MiB (2097152 bytes)"});
}

TEST(RobustReaders, DuplicateKeysAreRefusedNamingTheKeyAndLine) {
  Scratch s;
  s.write("dup.json", "{\"controller\": {\n  \"D\": -5,\n  \"D\": 0.7\n}}");
  expectRefused(s.run(Scratch::cli(kParams + "dup.json"), bounded()),
                {"dup.json", "controller.D", "each key once", "line 3"});
  s.write("scn.json", R"({"segments": [{"type": "rest", "duration": 1, "duration": 2}]})");
  expectRefused(s.run(Scratch::cli("run --scenario scn.json"), bounded()),
                {"scn.json", "segments[0].duration", "each key once"});
}

TEST(RobustReaders, DenormalAndHugeValuesAreRefusedNamingTheField) {
  Scratch s;
  s.write("t2.json", R"({"anti_windup": {"T2": 5e-324}})");
  expectRefused(s.run(Scratch::cli(kParams + "t2.json"), bounded()),
                {"anti_windup.T2", ">= 1e-06", "5e-324", "t2.json"});
  s.write("t1.json", R"({"anti_windup": {"T1": 1e-300, "T2": 1e-301}})");
  expectRefused(s.run(Scratch::cli(kParams + "t1.json"), bounded()), {"anti_windup.T1"});
  s.write("arc.json", R"({"scenario": {"builtin": "custom", "start": [0, 0.3],
      "segments": [{"type": "arc", "center": [0, 0.25], "angle": 1e300, "duration": 1}]}})");
  expectRefused(s.run(Scratch::cli("run --params arc.json"), bounded()),
                {"scenario.segments[0].angle", "in [-1000, 1000] rad", "1e+300"});
  s.write("far.json", R"({"scenario": {"builtin": "custom", "start": [1e300, 0],
      "segments": [{"type": "rest", "duration": 1}]}})");
  expectRefused(s.run(Scratch::cli("run --params far.json"), bounded()),
                {"scenario.start[0]", "1e+300"});
  s.write("acc.json", R"({"scenario": {"builtin": "custom", "start": [0, 0.3],
      "segments": [{"type": "line", "to": [0.01, 0.3], "peak_accel": 5e-324}]}})");
  expectRefused(s.run(Scratch::cli("run --params acc.json"), bounded()),
                {"scenario.segments[0].peak_accel", "0, or in [1e-06"});
}

TEST(RobustReaders, AScenarioFilesOwnFieldsHaveTheSameBounds) {
  Scratch s;
  s.write("fast.json", R"({"speed_factor": 500, "segments": [{"type": "rest", "duration": 1}]})");
  expectRefused(s.run(Scratch::cli("run --scenario fast.json"), bounded()),
                {"fast.json: speed_factor", "in [0.01, 100]", "500"});
  s.write("arc.json", R"({"start": [0, 0.3],
      "segments": [{"type": "arc", "center": [0, 0.25], "angle": 1e300}]})");
  expectRefused(s.run(Scratch::cli("run --scenario arc.json"), bounded()),
                {"arc.json: segments[0].angle", "1e+300"});
  s.write("rest.json", R"({"segments": [{"type": "rest", "duration": 5e-324}]})");
  expectRefused(s.run(Scratch::cli("run --scenario rest.json"), bounded()),
                {"rest.json: segments[0].duration"});
}

TEST(RobustReaders, SyntaxErrorsNameTheFileLineAndColumn) {
  Scratch s;
  s.write("bad.json", "{\n  \"controller\": {\"D\": 0.7,}\n}");
  expectRefused(s.run(Scratch::cli(kParams + "bad.json"), bounded()),
                {"bad.json", "line 2", "column"});
  s.write("huge.json", R"({"controller": {"D": 1e999}})");
  expectRefused(s.run(Scratch::cli(kParams + "huge.json"), bounded()),
                {"controller.D", "a finite number", "huge.json", "line 1"});
}

}  // namespace

namespace {

// Found by params_json_fuzz: an empty key was refused with an empty field name.
TEST(RobustReaders, AnEmptyKeyIsNamedAsItsJsonText) {
  fivebar::robustness::Scratch s;
  s.write("p.json", "{\"\": 1}");
  const auto r = s.run(fivebar::robustness::Scratch::cli("run --params p.json"));
  EXPECT_EQ(r.code, 2) << r.describe() << r.err;
  EXPECT_NE(r.err.find("\"\": expected a known field"), std::string::npos) << r.err;
}

TEST(RobustReaders, AMessageQuotingBadBytesIsValidUtf8) {
  // The JSON parser's message quotes the bytes it last read; stderr stays well-formed UTF-8.
  Scratch s;
  s.write("ff.json", "{\"a\": \xff\xfe}");
  const RunResult r = s.run(Scratch::cli(kParams + "ff.json"), bounded());
  expectRefused(r, {"ff.json", "line 1, column 7"});
  EXPECT_TRUE(fivebar::isValidUtf8(r.err)) << r.err;
}

}  // namespace
