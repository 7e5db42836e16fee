// Robustness, class "data loss" (issue #13): every file `fivebar` writes goes through the one
// atomic writer (core/io/atomic_file), and standard output is checked. Driven through the CLI:
// a full stdout, a symlink, a read-only target, device nodes, FIFOs, directories, the command's
// own input, a name of 252 characters, and kill -9 in the middle of a large write.
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/robustness/robustness_support.hpp"

namespace {

using fivebar::robustness::RunLimits;
using fivebar::robustness::Scratch;
namespace fs = std::filesystem;

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

mode_t modeOf(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 ? st.st_mode : 0;
}

bool isSymlink(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

/// A parameter set whose run lasts long and writes a large trace (tens of MB).
std::string longRunParams(double tEnd) {
  return "{\"simulation\": {\"t_end\": " + std::to_string(tEnd) + "}}\n";
}

TEST(RobustnessWriters, AFullStdoutExitsOneWithTheReason) {
  Scratch s;
  // Small outputs (written at exit) and large ones (failing in the middle of the output).
  for (const std::string args :
       {"export --format c", "export --format yaml --out -",
        "export --format json --out /dev/stdout", "params", "params --schema",
        "params --schema-markdown", "run", "compare --modes awca,saturated", "analyze", "workspace",
        "--help"}) {
    const auto r = s.run(Scratch::cli(args) + " > /dev/full");
    EXPECT_EQ(r.code, 1) << args << ": " << r.describe() << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "No space left on device")) << args << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "standard output")) << args << ": " << r.err;
  }
  // The same commands into a pipe succeed (the check does not get in the way).
  const auto ok = s.run(Scratch::cli("export --format c") + " | wc -c");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_GT(std::stol(ok.out), 1000);
}

TEST(RobustnessWriters, ATraceThroughASymlinkKeepsTheLink) {
  Scratch s;
  fs::create_directory(s / "results");
  s.write("results/trace.csv", "old\n");
  fs::permissions(s / "results/trace.csv", fs::perms(0640));
  fs::create_symlink("results/trace.csv", s / "trace.csv");
  const auto r = s.run(Scratch::cli("run --trace trace.csv --metrics m.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(isSymlink(s / "trace.csv")) << "the symlink was replaced by a regular file";
  const std::string csv = s.read("results/trace.csv");
  EXPECT_EQ(csv.rfind("t,", 0), 0u) << csv.substr(0, 80);
  EXPECT_GT(csv.size(), 100000u);
  EXPECT_EQ(modeOf(s / "results/trace.csv") & 07777, 0640u);
  EXPECT_EQ(s.list(), (std::vector<std::string>{"m.json", "results", "trace.csv"}));
}

TEST(RobustnessWriters, AReadOnlyTargetIsRefusedAndUnchanged) {
  // As root, chmod does not stop a write: the writer itself refuses a target without any write
  // bit (chmod a-w), with the system's reason. The test holds for root and for other users.
  Scratch s;
  s.write("fivebar_aw.h", "/* keep me */\n");
  fs::permissions(s / "fivebar_aw.h", fs::perms(0444));
  auto r = s.run(Scratch::cli("export --format c --out fivebar_aw.h"));
  EXPECT_EQ(r.code, 1) << r.describe() << "\n" << r.err;
  EXPECT_TRUE(contains(r.err, "fivebar_aw.h")) << r.err;
  EXPECT_TRUE(contains(r.err, "Permission denied")) << r.err;
  EXPECT_EQ(s.read("fivebar_aw.h"), "/* keep me */\n");
  EXPECT_EQ(modeOf(s / "fivebar_aw.h") & 07777, 0444u);
  EXPECT_EQ(s.list(), std::vector<std::string>{"fivebar_aw.h"});
  // A writable target is replaced and keeps its mode.
  s.write("p.json", "{}\n");
  fs::permissions(s / "p.json", fs::perms(0604));
  r = s.run(Scratch::cli("export --format json --out p.json"));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(modeOf(s / "p.json") & 07777, 0604u);
  EXPECT_TRUE(contains(s.read("p.json"), "\"controller\""));
}

TEST(RobustnessWriters, DeviceNodesAreRefusedAndKept) {
  Scratch s;
  std::vector<std::string> targets{"/dev/null"};
  // A device node of our own (root may mknod): the "--trace onto a device node".
  if (::mknod((s / "devnull").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0)
    targets.push_back("devnull");
  fs::create_symlink("/dev/null", s / "null-link");
  targets.push_back("null-link");
  for (const std::string& t : targets) {
    const auto r = s.run(Scratch::cli("run --trace " + t));
    EXPECT_EQ(r.code, 2) << t << ": " << r.describe() << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, t)) << r.err;
    EXPECT_TRUE(contains(r.err, "a character device")) << r.err;
  }
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  if (targets.size() == 3) {
    EXPECT_TRUE(fs::is_character_file(s / "devnull"));
  }
  EXPECT_TRUE(isSymlink(s / "null-link"));
  // A directory is refused as well.
  fs::create_directory(s / "out");
  const auto r = s.run(Scratch::cli("export --format c --out out"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "a directory")) << r.err;
}

TEST(RobustnessWriters, AFifoAsOutputIsRefusedWithoutBlocking) {
  Scratch s;
  ASSERT_EQ(::mkfifo((s / "fifo").c_str(), 0644), 0);
  RunLimits l;
  l.timeoutSeconds = 10;
  for (const std::string args :
       {"export --format c --out fifo", "run --trace fifo", "run --metrics fifo",
        "compare --modes awca --json fifo", "analyze --json fifo", "workspace --csv fifo"}) {
    const auto r = s.run(Scratch::cli(args), l);
    EXPECT_FALSE(r.timedOut) << args << " blocked on the FIFO";
    EXPECT_EQ(r.code, 2) << args << ": " << r.describe() << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "fifo: expected a regular file")) << args << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "FIFO")) << r.err;
    EXPECT_LT(r.seconds, 5.0) << args;
  }
  EXPECT_TRUE(fs::is_fifo(s / "fifo"));
}

TEST(RobustnessWriters, AnInputAsOutputIsRefusedAndUnchanged) {
  Scratch s;
  const std::string params = "{\"controller\": {\"D\": 0.7}}\n";
  s.write("params.json", params);
  fs::create_symlink("params.json", s / "alias.json");
  fs::create_hard_link(s / "params.json", s / "hard.json");
  s.write("scenario.json",
          "{\"start\": [0.3, 0.2], \"segments\": [{\"type\": \"line\", "
          "\"to\": [0.32, 0.2], \"duration\": 0.2}]}\n");
  const std::string scenario = s.read("scenario.json");
  for (const std::string args :
       {"run --params params.json --trace params.json",
        "run --params params.json --trace alias.json", "run --params params.json --trace hard.json",
        "run --params params.json --metrics params.json",
        "compare --params params.json --modes awca --json params.json",
        "export --params params.json --format json --out params.json",
        "analyze --params params.json --json params.json",
        "workspace --params params.json --csv params.json",
        "import --format json --in params.json --out params.json",
        "run --scenario scenario.json --trace scenario.json"}) {
    const auto r = s.run(Scratch::cli(args));
    EXPECT_EQ(r.code, 2) << args << ": " << r.describe() << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "the command's inputs")) << args << ": " << r.err;
    EXPECT_EQ(s.read("params.json"), params) << args;
    EXPECT_EQ(s.read("scenario.json"), scenario) << args;
  }
  EXPECT_TRUE(isSymlink(s / "alias.json"));
}

TEST(RobustnessWriters, NamesUpToNameMaxWork) {
  Scratch s;
  for (const std::size_t len : {252u, 255u}) {
    const std::string name = std::string(len - 4, 'n') + ".csv";
    auto r = s.run(Scratch::cli("run --trace " + name));
    EXPECT_EQ(r.code, 0) << len << ": " << r.err;
    EXPECT_EQ(s.read(name).rfind("t,", 0), 0u);
    r = s.run(Scratch::cli("run --trace " + name));  // replacing it
    EXPECT_EQ(r.code, 0) << len << ": " << r.err;
    r = s.run("FIVEBAR_ATOMIC_NO_TMPFILE=1 " + Scratch::cli("run --trace " + name));
    EXPECT_EQ(r.code, 0) << len << " (named temporary): " << r.err;
  }
  EXPECT_EQ(s.list().size(), 2u);
}

/// Runs `fivebar run` with a long trace in the background, waits until its temporary in the
/// directory holds at least minBytes, kills it with SIGKILL and prints "killed" (or "finished"
/// when it ended first). The temporary is found through /proc/PID/fd.
std::string killDuringWrite(const std::string& env, std::size_t minBytes) {
  return env + " " + Scratch::cli("run --params long.json --trace trace.csv") +
         " > /dev/null 2>&1 &\n"
         "pid=$!\n"
         "dir=$(pwd -P)\n"
         "seen=0; i=0\n"
         "while [ $i -lt 6000 ] && [ $seen = 0 ] && kill -0 $pid 2>/dev/null; do\n"
         "  for f in /proc/$pid/fd/*; do\n"
         "    case \"$(readlink $f 2>/dev/null)\" in \"$dir\"/*)\n"
         "      n=$(stat -L -c %s $f 2>/dev/null || echo 0)\n"
         "      [ \"$n\" -ge " +
         std::to_string(minBytes) +
         " ] && seen=1 ;;\n"
         "    esac\n"
         "  done\n"
         "  grep -q '^State:.*Z' /proc/$pid/status 2>/dev/null && break\n"
         "  i=$((i + 1)); [ $seen = 0 ] && sleep 0.01\n"
         "done\n"
         "kill -9 $pid 2>/dev/null\n"
         "wait $pid; st=$?\n"
         "if [ $st = 137 ] && [ $seen = 1 ]; then echo killed; else echo \"finished $st $seen\"; "
         "fi\n";
}

TEST(RobustnessWriters, KillNineDuringALargeWriteLeavesNothingBehind) {
  Scratch s;
  s.write("long.json", longRunParams(60.0));  // 240 000 samples, ~ 90 MB of CSV
  s.write("trace.csv", "old trace\n");
  RunLimits l;
  l.timeoutSeconds = 100;
  const auto r = s.run(killDuringWrite("", 1 << 20), l);
  ASSERT_FALSE(r.timedOut);
  ASSERT_EQ(r.out, "killed\n") << "the run was not killed in the middle of its write: " << r.out
                               << r.err;
  EXPECT_EQ(s.list(), (std::vector<std::string>{"long.json", "trace.csv"}));
  EXPECT_EQ(s.read("trace.csv"), "old trace\n");
}

TEST(RobustnessWriters, ATemporaryLeftByAKillIsRemovedByTheNextWrite) {
  // Without O_TMPFILE (forced), the temporary has a name (.fbtmp-PID-...) while it is written;
  // a kill -9 leaves it, and the next write into the directory removes it (its PID is gone).
  Scratch s;
  s.write("long.json", longRunParams(60.0));
  RunLimits l;
  l.timeoutSeconds = 100;
  const auto r = s.run(killDuringWrite("FIVEBAR_ATOMIC_NO_TMPFILE=1", 1 << 20), l);
  ASSERT_FALSE(r.timedOut);
  ASSERT_EQ(r.out, "killed\n") << r.out << r.err;
  std::vector<std::string> names = s.list();
  ASSERT_EQ(names.size(), 2u);
  EXPECT_EQ(names[0].rfind(".fbtmp-", 0), 0u) << names[0];
  EXPECT_LT(names[0].size(), 40u);
  EXPECT_EQ(names[1], "long.json");
  const auto w = s.run(Scratch::cli("export --format c --out fivebar_aw.h"));
  ASSERT_EQ(w.code, 0) << w.err;
  EXPECT_EQ(s.list(), (std::vector<std::string>{"fivebar_aw.h", "long.json"}));
}

}  // namespace
