// The one atomic writer (core/io/atomic_file): symlinks, modes, owners, refusals, name lengths,
// temporaries, checked writes, standard output.
#include "core/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace fivebar {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "fivebar-atomic-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    ::unsetenv("FIVEBAR_ATOMIC_NO_TMPFILE");
  }
  void TearDown() override {
    ::unsetenv("FIVEBAR_ATOMIC_NO_TMPFILE");
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  void put(const std::string& name, const std::string& text) const {
    std::ofstream f(dir_ / name, std::ios::binary);
    f << text;
    ASSERT_TRUE(f.good());
  }
  std::string get(const std::string& name) const {
    std::ifstream f(dir_ / name, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
  }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& e : fs::directory_iterator(dir_)) n.push_back(e.path().filename());
    std::sort(n.begin(), n.end());
    return n;
  }
  mode_t modeOf(const std::string& name) const {
    struct stat st {};
    EXPECT_EQ(::stat(p(name).c_str(), &st), 0);
    return st.st_mode & 07777;
  }
  bool isLink(const std::string& name) const {
    struct stat st {};
    return ::lstat(p(name).c_str(), &st) == 0 && S_ISLNK(st.st_mode);
  }
  fs::path dir_;
};

/// Runs body in a child process (for rlimits, signals, stdout redirections); returns its exit
/// code, or 100 + signal.
int inChild(const std::function<int()>& body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 99;
    try {
      code = body();
    } catch (...) {
      code = 98;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

TEST_F(AtomicFileTest, CreatesANewFileWithTheUmaskMode) {
  const mode_t old = ::umask(022);
  writeFileAtomic(p("new.txt"), "hello\n");
  ::umask(old);
  EXPECT_EQ(get("new.txt"), "hello\n");
  EXPECT_EQ(modeOf("new.txt"), 0644u);
  EXPECT_EQ(names(), std::vector<std::string>{"new.txt"});
}

TEST_F(AtomicFileTest, ReplacesAndKeepsTheMode) {
  put("a.txt", "old");
  ASSERT_EQ(::chmod(p("a.txt").c_str(), 0640), 0);
  writeFileAtomic(p("a.txt"), "new contents");
  EXPECT_EQ(get("a.txt"), "new contents");
  EXPECT_EQ(modeOf("a.txt"), 0640u);
  ASSERT_EQ(::chmod(p("a.txt").c_str(), 0604), 0);
  writeFileAtomic(p("a.txt"), "again");
  EXPECT_EQ(modeOf("a.txt"), 0604u);
  EXPECT_EQ(names(), std::vector<std::string>{"a.txt"});
}

TEST_F(AtomicFileTest, KeepsTheOwnerWhereItMaySetIt) {
  if (::geteuid() != 0) GTEST_SKIP() << "only root may give a file to another owner";
  put("owned.txt", "x");
  ASSERT_EQ(::chown(p("owned.txt").c_str(), 1234, 2345), 0);
  writeFileAtomic(p("owned.txt"), "y");
  struct stat st {};
  ASSERT_EQ(::stat(p("owned.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, 1234u);
  EXPECT_EQ(st.st_gid, 2345u);
}

TEST_F(AtomicFileTest, WritesThroughASymlinkAndKeepsIt) {
  fs::create_directory(dir_ / "real");
  put("real/target.csv", "old");
  ASSERT_EQ(::chmod(p("real/target.csv").c_str(), 0600), 0);
  fs::create_symlink("real/target.csv", dir_ / "link.csv");
  fs::create_symlink("link.csv", dir_ / "link2.csv");  // a chain, relative at each step
  writeFileAtomic(p("link2.csv"), "through the chain");
  EXPECT_TRUE(isLink("link.csv"));
  EXPECT_TRUE(isLink("link2.csv"));
  EXPECT_EQ(get("real/target.csv"), "through the chain");
  EXPECT_EQ(modeOf("real/target.csv"), 0600u);
  AtomicFile f(p("link.csv"));
  EXPECT_EQ(f.target(), p("real/target.csv"));
  f.abort();
  // An absolute link into another directory; a dangling link creates the file it names.
  fs::create_symlink(dir_ / "real" / "fresh.csv", dir_ / "dangling.csv");
  writeFileAtomic(p("dangling.csv"), "created");
  EXPECT_TRUE(isLink("dangling.csv"));
  EXPECT_EQ(get("real/fresh.csv"), "created");
  EXPECT_EQ(names(), (std::vector<std::string>{"dangling.csv", "link.csv", "link2.csv", "real"}));
}

TEST_F(AtomicFileTest, RefusesASymlinkLoopWithTheSystemsReason) {
  fs::create_symlink("b", dir_ / "a");
  fs::create_symlink("a", dir_ / "b");
  try {
    writeFileAtomic(p("a"), "x");
    FAIL() << "a loop was written";
  } catch (const FileError& e) {
    EXPECT_EQ(e.code(), ELOOP);
    EXPECT_NE(std::string(e.what()).find(std::strerror(ELOOP)), std::string::npos) << e.what();
  }
}

TEST_F(AtomicFileTest, RefusesAReadOnlyTargetEvenForRoot) {
  // Root's access(2) allows writing any file, so a file without any write bit is refused
  // explicitly: chmod a-w means "do not replace" for every user.
  put("ro.h", "keep me");
  ASSERT_EQ(::chmod(p("ro.h").c_str(), 0444), 0);
  try {
    writeFileAtomic(p("ro.h"), "overwritten");
    FAIL() << "a read-only file was replaced";
  } catch (const FileError& e) {
    EXPECT_EQ(e.code(), EACCES);
    const std::string what = e.what();
    EXPECT_NE(what.find(p("ro.h")), std::string::npos) << what;
    EXPECT_NE(what.find("Permission denied"), std::string::npos) << what;
  }
  EXPECT_EQ(get("ro.h"), "keep me");
  EXPECT_EQ(modeOf("ro.h"), 0444u);
  EXPECT_EQ(names(), std::vector<std::string>{"ro.h"});
}

TEST_F(AtomicFileTest, RefusesTargetsThatAreNotRegularFiles) {
  fs::create_directory(dir_ / "sub");
  ASSERT_EQ(::mkfifo(p("fifo").c_str(), 0644), 0);
  const int sock = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(sock, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string sp = p("sock");
  ASSERT_LT(sp.size(), sizeof addr.sun_path);
  std::strcpy(addr.sun_path, sp.c_str());
  ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  fs::create_symlink("/dev/null", dir_ / "to-null");
  const std::vector<std::pair<std::string, std::string>> cases{
      {p("sub"), "a directory"},
      {p("fifo"), "a FIFO"},
      {p("sock"), "a socket"},
      {"/dev/null", "a character device"},
      {p("to-null"), "a character device"}};
  for (const auto& [path, kind] : cases) {
    try {
      AtomicFile f(path);  // must not open (a FIFO would block) nor write anything
      FAIL() << path << " was accepted";
    } catch (const WriteRefused& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.field(), path);
      EXPECT_NE(what.find(kind), std::string::npos) << what;
      EXPECT_NE(what.find("regular file"), std::string::npos) << what;
    }
  }
  ::close(sock);
  EXPECT_TRUE(isLink("to-null"));
  EXPECT_TRUE(fs::is_fifo(dir_ / "fifo"));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST_F(AtomicFileTest, RefusesTheCommandsInputs) {
  put("params.json", "{}\n");
  fs::create_hard_link(dir_ / "params.json", dir_ / "hard.json");
  fs::create_symlink("params.json", dir_ / "soft.json");
  put("other.json", "{}\n");
  for (const std::string& target : {p("params.json"), p("hard.json"), p("soft.json")}) {
    try {
      writeFileAtomic(target, "trace", {"", "-", p("missing.json"), p("params.json")});
      FAIL() << target << " overwrote the input";
    } catch (const WriteRefused& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("input"), std::string::npos) << what;
      EXPECT_NE(what.find(p("params.json")), std::string::npos) << what;
    }
    EXPECT_EQ(get("params.json"), "{}\n");
  }
  // Another file is written; the input named through a symlink is protected as well.
  writeFileAtomic(p("other.json"), "out", {p("soft.json")});
  EXPECT_EQ(get("other.json"), "out");
  EXPECT_THROW(writeFileAtomic(p("params.json"), "x", {p("soft.json")}), WriteRefused);
}

TEST_F(AtomicFileTest, LongNamesUpToNameMaxWork) {
  for (const std::size_t len : {252u, 253u, 254u, 255u}) {
    const std::string name(len, static_cast<char>('a' + len - 252));
    writeFileAtomic(p(name), "long");
    EXPECT_EQ(get(name), "long");
    writeFileAtomic(p(name), "replaced");  // the replacing path (a named link, a rename)
    EXPECT_EQ(get(name), "replaced");
    ::setenv("FIVEBAR_ATOMIC_NO_TMPFILE", "1", 1);
    writeFileAtomic(p(name), "fallback");
    ::unsetenv("FIVEBAR_ATOMIC_NO_TMPFILE");
    EXPECT_EQ(get(name), "fallback");
  }
  EXPECT_EQ(names().size(), 4u);
}

TEST_F(AtomicFileTest, StreamsInChunksAndShowsNothingUntilCommit) {
  put("trace.csv", "old trace");
  AtomicFile f(p("trace.csv"));
  std::string expected;
  for (int i = 0; i < 200000; ++i) {  // ~ 3 MB: several buffer flushes
    const std::string row = std::to_string(i) + ",0.125,-3.5e-7\n";
    f.write(row);
    expected += row;
  }
  f.write(std::string(3 << 20, 'z'));  // one write larger than the buffer
  expected += std::string(3 << 20, 'z');
  EXPECT_EQ(f.bytesWritten(), expected.size());
  // With O_TMPFILE the temporary has no name: the directory holds the old file only.
  EXPECT_EQ(names(), std::vector<std::string>{"trace.csv"});
  EXPECT_EQ(get("trace.csv"), "old trace");
  f.commit();
  EXPECT_FALSE(f.isOpen());
  EXPECT_EQ(get("trace.csv"), expected);
  EXPECT_EQ(names(), std::vector<std::string>{"trace.csv"});
}

TEST_F(AtomicFileTest, AbortAndDestructorLeaveTheOldFile) {
  put("keep.txt", "old");
  for (const bool fallback : {false, true}) {
    if (fallback) ::setenv("FIVEBAR_ATOMIC_NO_TMPFILE", "1", 1);
    {
      AtomicFile f(p("keep.txt"));
      f.write(std::string(5 << 20, 'n'));
    }  // destroyed without commit
    EXPECT_EQ(get("keep.txt"), "old");
    EXPECT_EQ(names(), std::vector<std::string>{"keep.txt"});
    AtomicFile g(p("keep.txt"));
    g.write("new");
    g.abort();
    EXPECT_FALSE(g.isOpen());
    EXPECT_THROW(g.write("x"), Error);
    EXPECT_EQ(get("keep.txt"), "old");
    EXPECT_EQ(names(), std::vector<std::string>{"keep.txt"});
    // A new file that is never committed does not appear at all.
    {
      AtomicFile h(p("never.txt"));
      h.write("x");
    }
    EXPECT_EQ(names(), std::vector<std::string>{"keep.txt"});
  }
}

TEST_F(AtomicFileTest, FallbackUsesAShortHiddenNameAndCommits) {
  ::setenv("FIVEBAR_ATOMIC_NO_TMPFILE", "1", 1);
  put("f.txt", "old");
  AtomicFile f(p("f.txt"));
  f.write("new");
  const std::vector<std::string> during = names();
  ASSERT_EQ(during.size(), 2u);
  const std::string tmp = during[0];  // ".fbtmp-..." sorts before "f.txt"
  EXPECT_EQ(tmp.rfind(".fbtmp-" + std::to_string(::getpid()) + "-", 0), 0u) << tmp;
  EXPECT_LE(tmp.size(), 40u);
  f.commit();
  EXPECT_EQ(get("f.txt"), "new");
  EXPECT_EQ(names(), std::vector<std::string>{"f.txt"});
}

TEST_F(AtomicFileTest, RemovesStaleTemporariesOfDeadProcessesOnly) {
  // A dead process's pid: a child that has exited and been waited for.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string stale = ".fbtmp-" + std::to_string(dead) + "-abcdefgh";
  const std::string live = ".fbtmp-1-abcdefgh";  // pid 1 is alive
  const std::string foreign = ".fbtmp-x-notours";
  put(stale, "left by a kill -9");
  put(live, "in use");
  put(foreign, "not of the form");
  writeFileAtomic(p("out.txt"), "x");
  EXPECT_EQ(names(), (std::vector<std::string>{live, foreign, "out.txt"}));
}

TEST_F(AtomicFileTest, AFailedWriteThrowsTheReasonAndKeepsTheOldFile) {
  // RLIMIT_FSIZE makes write(2) fail with EFBIG past 64 KiB (SIGXFSZ ignored).
  put("big.csv", "old");
  for (const bool fallback : {false, true}) {
    const int code = inChild([&] {
      if (fallback) ::setenv("FIVEBAR_ATOMIC_NO_TMPFILE", "1", 1);
      ::signal(SIGXFSZ, SIG_IGN);
      const rlimit rl{64 << 10, 64 << 10};
      ::setrlimit(RLIMIT_FSIZE, &rl);
      try {
        AtomicFile f(p("big.csv"));
        for (int i = 0; i < 100; ++i) f.write(std::string(64 << 10, 'r'));
        f.commit();
      } catch (const FileError& e) {
        const std::string what = e.what();
        return e.code() == EFBIG && what.find(std::strerror(EFBIG)) != std::string::npos &&
                       what.find(p("big.csv")) != std::string::npos
                   ? 0
                   : 2;
      }
      return 1;  // no error seen
    });
    EXPECT_EQ(code, 0) << (fallback ? "named temporary" : "O_TMPFILE");
    EXPECT_EQ(get("big.csv"), "old");
    EXPECT_EQ(names(), std::vector<std::string>{"big.csv"});
  }
}

TEST_F(AtomicFileTest, AMissingDirectoryIsASystemError) {
  try {
    writeFileAtomic(p("no/such/dir/out.txt"), "x");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(e.code(), ENOENT) << e.what();
    EXPECT_NE(std::string(e.what()).find("out.txt"), std::string::npos) << e.what();
  }
}

TEST_F(AtomicFileTest, StdoutNamesWriteToStandardOutputChecked) {
  for (const char* name : {"-", "/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"})
    EXPECT_TRUE(isStdoutName(name)) << name;
  EXPECT_FALSE(isStdoutName("/dev/stderr"));
  EXPECT_FALSE(isStdoutName("./-x"));
  // Into a file: the bytes arrive in order after what std::cout printed before.
  const std::string out = p("stdout.txt");
  int code = inChild([&] {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    std::cout << "before\n";
    AtomicFile f("-");
    if (!f.toStdout()) return 3;
    f.write("streamed\n");
    f.commit();
    std::cout << "after\n";
    std::cout.flush();
    return 0;
  });
  EXPECT_EQ(code, 0);
  EXPECT_EQ(get("stdout.txt"), "before\nstreamed\nafter\n");
  // Into /dev/full: ENOSPC, not silence.
  code = inChild([&] {
    const int fd = ::open("/dev/full", O_WRONLY);
    ::dup2(fd, 1);
    try {
      writeFileAtomic("/dev/stdout", "a C header\n");
    } catch (const FileError& e) {
      return e.code() == ENOSPC &&
                     std::string(e.what()).find("No space left on device") != std::string::npos
                 ? 0
                 : 2;
    }
    return 1;
  });
  EXPECT_EQ(code, 0);
}

TEST_F(AtomicFileTest, CheckedStdoutKeepsTheReasonOfAnEarlyFailure) {
  // More than the stdout buffer is printed: the failure happens during the output, and the
  // check at exit still names ENOSPC (glibc's stdio would have lost it).
  const std::string err = p("stderr.txt");
  const int code = inChild([&]() -> int {
    const int full = ::open("/dev/full", O_WRONLY);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(full, 1);
    ::dup2(e, 2);
    checkStdoutAtExit("atomic_file_test");
    for (int i = 0; i < 100000; ++i) std::cout << "a line of output\n";
    std::exit(0);  // the exit check turns this into 1
  });
  EXPECT_EQ(code, 1);
  EXPECT_EQ(get("stderr.txt"),
            "atomic_file_test: failed: cannot write standard output: No space left on device\n");
}

TEST_F(AtomicFileTest, MovesOwnership) {
  put("m.txt", "old");
  AtomicFile a(p("m.txt"));
  a.write("moved");
  AtomicFile b(std::move(a));
  EXPECT_FALSE(a.isOpen());  // NOLINT(bugprone-use-after-move): the moved-from state is defined
  b.commit();
  EXPECT_EQ(get("m.txt"), "moved");
}

}  // namespace
}  // namespace fivebar
