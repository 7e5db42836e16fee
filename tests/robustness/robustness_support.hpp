#pragma once
// Support for the robustness suite: run a command as a child process with a wall-clock timeout
// and an address-space limit, capture its exit status, its output (bounded) and its peak
// resident memory, in a scratch directory of its own.

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace fivebar::robustness {

namespace fs = std::filesystem;

struct RunLimits {
  double timeoutSeconds = 30.0;
  /// RLIMIT_AS of the child in MiB (0 = none). Keeps a memory blow-up from taking the machine.
  long memoryLimitMiB = 4096;
  /// Bytes of stdout/stderr kept (the rest is counted, not stored).
  std::size_t outputLimit = 1 << 20;
};

struct RunResult {
  /// Exit status, or -1 when a signal ended the child (then `signal` names it).
  int code = -1;
  int signal = 0;
  bool timedOut = false;
  std::string out;  ///< stdout, at most RunLimits::outputLimit bytes
  std::string err;  ///< stderr, at most RunLimits::outputLimit bytes
  std::uintmax_t outBytes = 0, errBytes = 0;
  long peakRssKiB = 0;  ///< ru_maxrss of the child and its waited-for descendants
  double seconds = 0.0;
  /// "exit 2", "signal 11 (SIGSEGV)", "timed out after 30 s": for failure messages.
  std::string describe() const {
    if (timedOut) return "timed out after " + std::to_string(seconds) + " s";
    if (signal != 0) return "signal " + std::to_string(signal) + " (" + sigabbrev(signal) + ")";
    return "exit " + std::to_string(code);
  }
  static std::string sigabbrev(int s) {
    const char* d = ::strsignal(s);
    return d ? d : "?";
  }
};

/// A scratch directory for one test, removed at the end.
class Scratch {
 public:
  Scratch() {
    std::string tmpl = (fs::temp_directory_path() / "fivebar-robust-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  ~Scratch() {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;

  const fs::path& dir() const { return dir_; }
  fs::path operator/(const std::string& name) const { return dir_ / name; }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream f(dir_ / name, std::ios::binary);
    f << text;
    if (!f) throw std::runtime_error("cannot write " + (dir_ / name).string());
  }
  std::string read(const std::string& name) const {
    std::ifstream f(dir_ / name, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }
  /// Names in the directory (to check that nothing was left behind).
  std::vector<std::string> list() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }

  /// Runs `/bin/sh -c COMMAND` in the directory (so redirections such as `> /dev/full` and
  /// FIFOs work), in a process group of its own that is killed on timeout.
  RunResult run(const std::string& command, const RunLimits& limits = {}) const {
    const fs::path outFile = dir_ / ".robust-stdout", errFile = dir_ / ".robust-stderr";
    RunResult r;
    const auto start = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      ::setpgid(0, 0);
      if (::chdir(dir_.c_str()) != 0) ::_exit(126);
      const int in = ::open("/dev/null", O_RDONLY);
      const int out = ::open(outFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      const int err = ::open(errFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      if (in < 0 || out < 0 || err < 0) ::_exit(126);
      ::dup2(in, 0);
      ::dup2(out, 1);
      ::dup2(err, 2);
      if (limits.memoryLimitMiB > 0) {
        const rlim_t bytes = static_cast<rlim_t>(limits.memoryLimitMiB) << 20;
        const rlimit rl{bytes, bytes};
        ::setrlimit(RLIMIT_AS, &rl);
      }
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::setpgid(pid, pid);
    int status = 0;
    rusage usage{};
    const auto deadline = start + std::chrono::duration<double>(limits.timeoutSeconds);
    for (;;) {
      const pid_t w = ::wait4(pid, &status, WNOHANG, &usage);
      if (w == pid) break;
      if (std::chrono::steady_clock::now() > deadline) {
        r.timedOut = true;
        ::kill(-pid, SIGKILL);
        ::wait4(pid, &status, 0, &usage);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    // Whatever the shell left running in its group goes too.
    ::kill(-pid, SIGKILL);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.peakRssKiB = usage.ru_maxrss;
    if (!r.timedOut) {
      if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    }
    auto slurp = [&](const fs::path& p, std::string& text, std::uintmax_t& size) {
      std::error_code ec;
      size = fs::file_size(p, ec);
      if (ec) size = 0;
      std::ifstream f(p, std::ios::binary);
      text.resize(std::min<std::uintmax_t>(size, limits.outputLimit));
      f.read(text.data(), static_cast<std::streamsize>(text.size()));
      fs::remove(p, ec);
    };
    slurp(outFile, r.out, r.outBytes);
    slurp(errFile, r.err, r.errBytes);
    return r;
  }

  /// `'PATH-TO-fivebar' ARGS` for run().
  static std::string cli(const std::string& args) {
    return std::string("'") + FIVEBAR_CLI + "' " + args;
  }

 private:
  fs::path dir_;
};

/// A string nested DEPTH deep: open^depth + inner + close^depth.
inline std::string nested(std::size_t depth, const std::string& open, const std::string& close,
                          const std::string& inner = "") {
  std::string s;
  s.reserve(depth * (open.size() + close.size()) + inner.size());
  for (std::size_t i = 0; i < depth; ++i) s += open;
  s += inner;
  for (std::size_t i = 0; i < depth; ++i) s += close;
  return s;
}

}  // namespace fivebar::robustness
