#pragma once
// fivebar-controller as a child process for tests and benchmarks: fork/exec with --port 0, the
// port read from its "listening on 127.0.0.1:PORT" line, stdout readable line by line.

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fivebar::testing {

/// The controller process: started with --port 0, its stdout read through a pipe.
class ControllerProcess {
 public:
  /// `program`: the fivebar-controller executable; `args` follow "--port 0".
  ControllerProcess(const std::string& program, std::vector<std::string> args) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      ::close(fds[0]);
      ::close(fds[1]);
      std::vector<std::string> all{program, "--port", "0"};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    out_ = fds[0];
    const std::string line = readLine(10000);
    const std::string prefix = "listening on 127.0.0.1:";
    if (line.rfind(prefix, 0) != 0) throw std::runtime_error("controller said: '" + line + "'");
    port_ = static_cast<std::uint16_t>(std::stoi(line.substr(prefix.size())));
  }
  ~ControllerProcess() {
    if (pid_ > 0) terminate(10000);  // a controller that ignores SIGTERM is killed, not awaited
    ::close(out_);
  }
  std::uint16_t port() const { return port_; }
  pid_t pid() const { return pid_; }
  /// SIGTERM, then waits up to timeoutMs for the exit: its wait status, or -1 when the process
  /// did not stop in time (it is then killed with SIGKILL).
  int terminate(int timeoutMs) {
    ::kill(pid_, SIGTERM);
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return status;
      }
      ::usleep(10000);
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return -1;
  }
  bool alive() const {
    return pid_ > 0 && ::kill(pid_, 0) == 0 && ::waitpid(pid_, nullptr, WNOHANG) == 0;
  }

  /// One line of stdout within timeoutMs ("" on timeout).
  std::string readLine(int timeoutMs) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    while (std::chrono::steady_clock::now() < until) {
      const auto nl = buf_.find('\n');
      if (nl != std::string::npos) {
        std::string line = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return line;
      }
      pollfd p{out_, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0) {
        char b[512];
        const ssize_t n = ::read(out_, b, sizeof b);
        if (n <= 0) break;
        buf_.append(b, static_cast<std::size_t>(n));
      }
    }
    return {};
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::uint16_t port_ = 0;
  std::string buf_;
};

}  // namespace fivebar::testing
