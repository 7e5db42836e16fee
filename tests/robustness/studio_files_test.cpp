// The studio against bad files, as the real fivebar-studio process (offscreen): a deep or
// corrupt autosave is kept aside and reported, never a crash; a FIFO or /dev/zero on the command
// line is refused at once; a bad file exits 2 naming why; an instance killed with SIGKILL has its
// autosave offered at the next start with its time and differences; two instances write two
// autosaves; a run of an hour opens in bounded memory. The studio is told to exit after loading
// with --quit-after-load, which lists the offered autosaves on stdout and keeps them.
#include <gtest/gtest.h>

#include <regex>

#include "tests/robustness/robustness_support.hpp"

#ifdef FIVEBAR_STUDIO

namespace {

using fivebar::robustness::nested;
using fivebar::robustness::RunLimits;
using fivebar::robustness::RunResult;
using fivebar::robustness::Scratch;
namespace fs = std::filesystem;

/// The studio in a home of its own (settings, autosaves) inside the scratch directory.
std::string studio(const Scratch& s, const std::string& args) {
  const std::string d = s.dir().string();
  return "env HOME='" + d + "/home' XDG_DATA_HOME='" + d + "/data' XDG_CONFIG_HOME='" + d +
         "/config' XDG_CACHE_HOME='" + d + "/cache' XDG_RUNTIME_DIR='" + d +
         "/run' QT_QPA_PLATFORM=offscreen '" FIVEBAR_STUDIO "' " + args;
}

/// Where the studio keeps its autosaves (QStandardPaths::AppDataLocation).
fs::path autosaveDir(const Scratch& s) {
  return s.dir() / "data" / "FIVEBAR" / "FIVEBAR Anti-Windup Studio";
}

void prepareHome(const Scratch& s) {
  for (const char* d : {"home", "data", "config", "cache", "run"}) fs::create_directories(s / d);
  fs::permissions(s / "run", fs::perms::owner_all, fs::perm_options::replace);
  fs::create_directories(autosaveDir(s));
}

std::vector<std::string> matching(const fs::path& dir, const std::regex& re) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (std::regex_match(e.path().filename().string(), re)) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

const std::regex kInstanceAutosave(R"(autosave-\d{8}T\d{6}-\d+(-\d+)?\.json)");
const std::regex kCorruptAutosave(
    R"(autosave-corrupt-\d{4}-\d{2}-\d{2}T\d{2}-\d{2}-\d{2}(-\d+)?\.json)");

std::string paramSet(const std::string& body) {
  return "{\"format\": \"fivebar-params\", \"version\": 1" + body + "}\n";
}

TEST(StudioFiles, ADeepAutosaveIsKeptAsideNotACrash) {
  Scratch s;
  prepareHome(s);
  // Left by an instance that died: 100 000 nested arrays.
  const fs::path deep = autosaveDir(s) / "autosave-20261201T100000-4242.json";
  {
    std::ofstream f(deep);
    f << nested(100000, "[", "]");
  }
  RunLimits l;
  l.timeoutSeconds = 90;
  const RunResult r = s.run(studio(s, "--quit-after-load"), l);
  ASSERT_FALSE(r.timedOut) << r.describe();
  ASSERT_EQ(r.signal, 0) << r.describe() << "\n" << r.err;
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("could not be read"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(deep.string()), std::string::npos) << r.err;
  EXPECT_LT(r.errBytes, 4096u) << "the message is short, not the file echoed";
  const auto kept = matching(autosaveDir(s), kCorruptAutosave);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(fs::file_size(kept.front()), 200000u) << "kept byte for byte";
  EXPECT_FALSE(fs::exists(deep));
  EXPECT_NE(r.err.find(kept.front()), std::string::npos) << r.err;
  // The next start neither crashes nor reports it again.
  const RunResult again = s.run(studio(s, "--quit-after-load"), l);
  EXPECT_EQ(again.code, 0) << again.describe() << "\n" << again.err;
  EXPECT_EQ(again.err.find("could not be read"), std::string::npos) << again.err;
}

TEST(StudioFiles, AFifoOrDevZeroOnTheCommandLineIsRefusedAtOnce) {
  Scratch s;
  prepareHome(s);
  ASSERT_EQ(::mkfifo((s / "set.json").c_str(), 0600), 0);
  RunLimits l;
  l.timeoutSeconds = 30;
  l.memoryLimitMiB = 8192;
  for (const std::string& file : {std::string("set.json"), std::string("/dev/zero")}) {
    const RunResult r = s.run(studio(s, file), l);
    ASSERT_FALSE(r.timedOut) << file << ": " << r.describe();
    EXPECT_EQ(r.code, 2) << file << ": " << r.describe() << "\n" << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_LT(r.peakRssKiB, 512 * 1024) << file << " was read into memory";
  }
}

TEST(StudioFiles, ABadFileOnTheCommandLineExits2NamingWhy) {
  Scratch s;
  prepareHome(s);
  s.write("bounds.json", paramSet(", \"anti_windup\": {\"T2\": 0.5}"));
  s.write("truncated.json", paramSet(", \"controller\": {\"D\": 0.7}").substr(0, 40));
  RunLimits l;
  l.timeoutSeconds = 30;
  RunResult r = s.run(studio(s, "bounds.json"), l);
  EXPECT_EQ(r.code, 2) << r.describe() << "\n" << r.err;
  EXPECT_NE(r.err.find("anti_windup.T2"), std::string::npos) << r.err;
  r = s.run(studio(s, "truncated.json"), l);
  EXPECT_EQ(r.code, 2) << r.describe() << "\n" << r.err;
  EXPECT_NE(r.err.find("line"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("column"), std::string::npos) << r.err;
  // Refused before any window: no autosave was left behind to offer.
  EXPECT_TRUE(matching(autosaveDir(s), kInstanceAutosave).empty());
}

TEST(StudioFiles, AKilledStudiosAutosaveIsOfferedAtTheNextStart) {
  Scratch s;
  prepareHome(s);
  s.write("set.json", paramSet(", \"controller\": {\"D\": 0.9}"));
  // A studio editing set.json, killed with SIGKILL once its autosave is written.
  const std::string dir = autosaveDir(s).string();
  RunLimits l;
  l.timeoutSeconds = 60;
  RunResult r =
      s.run("(" + studio(s, "set.json") + ") & pid=$!; for i in $(seq 300); do " + "ls '" + dir +
                "'/autosave-*.json >/dev/null 2>&1 && break; " +
                "sleep 0.1; done; sleep 0.3; kill -9 $pid; wait $pid; " + "ls '" + dir + "'",
            l);
  ASSERT_FALSE(r.timedOut) << r.describe();
  ASSERT_EQ(matching(autosaveDir(s), kInstanceAutosave).size(), 1u) << r.out << r.err;
  // The file changes on disk since: the autosave now differs from it.
  s.write("set.json", paramSet(", \"controller\": {\"D\": 1.1}"));
  r = s.run(studio(s, "--quit-after-load"), l);
  ASSERT_EQ(r.code, 0) << r.describe() << "\n" << r.err;
  EXPECT_NE(r.out.find("autosave offered:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("set.json"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("controller.D: 1.1 → 0.9"), std::string::npos) << r.out;
  EXPECT_TRUE(
      std::regex_search(r.out, std::regex(R"(Written \d{4}-\d{2}-\d{2} \d{2}:\d{2}:\d{2})")))
      << r.out;
  // Offered, not taken: still there for the next start.
  EXPECT_EQ(matching(autosaveDir(s), kInstanceAutosave).size(), 1u);
}

TEST(StudioFiles, TwoRunningStudiosWriteTwoAutosaves) {
  Scratch s;
  prepareHome(s);
  s.write("a.json", paramSet(", \"controller\": {\"D\": 0.8}"));
  s.write("b.json", paramSet(", \"controller\": {\"D\": 1.2}"));
  const std::string dir = autosaveDir(s).string();
  RunLimits l;
  l.timeoutSeconds = 60;
  const RunResult r = s.run("(" + studio(s, "a.json") + ") & a=$!; (" + studio(s, "b.json") +
                                ") & b=$!; " + "for i in $(seq 300); do [ $(ls '" + dir +
                                "' | grep -c '^autosave-.*json$') -ge 2 ] " +
                                "&& break; sleep 0.1; done; sleep 0.3; kill -9 $a $b; wait",
                            l);
  ASSERT_FALSE(r.timedOut) << r.describe();
  const auto saves = matching(autosaveDir(s), kInstanceAutosave);
  ASSERT_EQ(saves.size(), 2u) << r.err;
  std::ifstream f0(saves[0]), f1(saves[1]);
  const std::string t0((std::istreambuf_iterator<char>(f0)), {});
  const std::string t1((std::istreambuf_iterator<char>(f1)), {});
  const bool a0 = t0.find("0.8") != std::string::npos, b1 = t1.find("1.2") != std::string::npos;
  const bool b0 = t0.find("1.2") != std::string::npos, a1 = t1.find("0.8") != std::string::npos;
  EXPECT_TRUE((a0 && b1) || (b0 && a1)) << "each instance's own set:\n" << t0 << "\n" << t1;
}

TEST(StudioFiles, AnHourLongRunOpensInBoundedMemory) {
  Scratch s;
  prepareHome(s);
  // simulation.t_end at its bound: 3600 s at 4 kHz, 14.4 M samples (one mode compared, the
  // ideal plant, to keep the test short; the memory is the same per mode).
  s.write("hour.json", paramSet(", \"simulation\": {\"t_end\": 3600}, \"plant\": {\"type\": "
                                "\"ideal\"}"));
  fs::create_directories(s / "config" / "FIVEBAR");
  s.write("config/FIVEBAR/FIVEBAR Anti-Windup Studio.conf", "[run]\nmodes=awca\n");
  RunLimits l;
  l.timeoutSeconds = 600;
  l.memoryLimitMiB = 0;  // measured, not limited: the address space of a reserve is no use
  const RunResult r = s.run(studio(s, "--quit-after-load hour.json"), l);
  ASSERT_FALSE(r.timedOut) << r.describe();
  ASSERT_EQ(r.code, 0) << r.describe() << "\n" << r.err;
  EXPECT_NE(r.out.find("loaded hour.json: 1 modes simulated"), std::string::npos) << r.out;
  EXPECT_LT(r.peakRssKiB, 1536 * 1024) << "peak RSS " << r.peakRssKiB / 1024 << " MiB";
  std::printf("[ figures ] a 3600 s run opened in %.1f s, peak RSS %ld MiB\n", r.seconds,
              r.peakRssKiB / 1024);
}

}  // namespace

#endif  // FIVEBAR_STUDIO
