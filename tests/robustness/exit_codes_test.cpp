// Robustness of the command line's answers (issue #13, "Wrong exit code or unclear message",
// "Silently accepted"): every bad word in a list or enum option, an empty list item, and an
// unknown command exit 2 with a message naming the word, wherever it appears.
#include <gtest/gtest.h>

#include "tests/robustness/robustness_support.hpp"

namespace {

using fivebar::robustness::RunLimits;
using fivebar::robustness::RunResult;
using fivebar::robustness::Scratch;

RunLimits bounded() {
  RunLimits l;
  l.timeoutSeconds = 30;
  l.memoryLimitMiB = 1024;
  return l;
}

void expectBadInput(const Scratch& s, const std::string& args,
                    const std::vector<std::string>& words) {
  const RunResult r = s.run(Scratch::cli(args), bounded());
  ASSERT_FALSE(r.timedOut) << args << ": " << r.describe();
  ASSERT_EQ(r.signal, 0) << args << ": " << r.describe();
  EXPECT_EQ(r.code, 2) << args << ": " << r.describe() << "\n" << r.err;
  for (const std::string& w : words)
    EXPECT_NE(r.err.find(w), std::string::npos)
        << args << ": stderr lacks \"" << w << "\": " << r.err;
  EXPECT_TRUE(r.out.empty()) << args
                             << ": nothing on stdout for bad input: " << r.out.substr(0, 200);
}

TEST(RobustExitCodes, AnUnknownModeIsNamedWhereverItAppears) {
  Scratch s;
  for (const char* list : {"awca,bogus", "bogus,awca", "awca,awcs,bogus", "bogus"})
    expectBadInput(s, std::string("compare --modes ") + list, {"--modes", "\"bogus\"", "awca"});
  expectBadInput(s, "analyze --modes awca,bogus", {"--modes", "bogus"});
}

TEST(RobustExitCodes, AnEmptyListItemIsRefused) {
  Scratch s;
  for (const char* list : {"awca,,awcs", ",awca", "awca,", ","})
    expectBadInput(s, std::string("compare --modes '") + list + "'", {"--modes", "an empty item"});
  expectBadInput(s, "analyze --modes awca,,awcs", {"--modes", "empty"});
}

TEST(RobustExitCodes, AnUnknownCommandIsNamedWithTheCommands) {
  Scratch s;
  expectBadInput(s, "bogus", {"unknown command \"bogus\"", "run", "compare", "import"});
  expectBadInput(s, "bogus --params x.json", {"\"bogus\""});
}

TEST(RobustExitCodes, EveryEnumOptionNamesTheBadWord) {
  Scratch s;
  expectBadInput(s, "run --mode bogus", {"--mode", "bogus"});
  expectBadInput(s, "run --plant bogus", {"--plant", "bogus"});
  expectBadInput(s, "compare --modes awca,linear --normalize bogus", {"--normalize", "bogus"});
  expectBadInput(s, "compare --plant bogus", {"--plant", "bogus"});
  expectBadInput(s, "export --format bogus", {"format", "bogus"});
  expectBadInput(s, "import --format bogus --in /dev/null", {"format", "bogus"});
  expectBadInput(s, "analyze --direction bogus 1", {"--direction", "bogus"});
  expectBadInput(s, "analyze --realization bogus", {"--realization", "bogus"});
  expectBadInput(s, "params --preset bogus", {"bogus"});
  expectBadInput(s, "run --scenario bogus", {"bogus", "No such file"});
  expectBadInput(s, "workspace --grid 0", {"--grid"});
}

TEST(RobustExitCodes, ADirectoryAsParamsSaysSo) {
  Scratch s;
  expectBadInput(s, "run --params .", {"is a directory"});
  const RunResult r = s.run(Scratch::cli("run --params ."), bounded());
  EXPECT_EQ(r.err.find("syntax error"), std::string::npos) << r.err;
}

}  // namespace
