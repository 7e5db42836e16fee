#include "core/io/read_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/common/error.hpp"

namespace fivebar {
namespace {

/// Closes the descriptor on every way out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

const char* kindOf(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

std::string quotedPath(const std::string& path) {
  // The path as the user gave it (bounded: a message never echoes a huge argument).
  return "\"" + (path.size() > 200 ? path.substr(0, 200) + "..." : path) + "\"";
}

}  // namespace

std::string byteBoundText(std::size_t bytes) {
  std::string s;
  if (bytes >= (std::size_t{1} << 20) && bytes % (std::size_t{1} << 20) == 0)
    s = std::to_string(bytes >> 20) + " MiB (";
  else if (bytes >= 1024 && bytes % 1024 == 0)
    s = std::to_string(bytes >> 10) + " KiB (";
  else
    return std::to_string(bytes) + " bytes";
  return s + std::to_string(bytes) + " bytes)";
}

std::string readBoundedTextFile(const std::string& path, const std::string& what,
                                std::size_t maxBytes) {
  if (path.empty()) throw ParamError("(" + what + ")", "a file name", "an empty one");
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC)};
  if (f.fd < 0) {
    const int e = errno;
    throw ParamError(path, "a readable " + what, std::strerror(e), "cannot open it");
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) {
    const int e = errno;
    throw Error("cannot stat " + quotedPath(path) + ": " + std::strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    const std::string kind = kindOf(st.st_mode);
    throw ParamError(path, "a regular file (the " + what + ")", kind,
                     "the " + what + " " + quotedPath(path) + " is " + kind);
  }
  const std::string bound = "a file of at most " + byteBoundText(maxBytes);
  if (st.st_size > 0 && static_cast<std::uintmax_t>(st.st_size) > maxBytes)
    throw ParamError(path, bound + " (the " + what + ")",
                     std::to_string(static_cast<std::uintmax_t>(st.st_size)) + " bytes");
  // A regular file never blocks; cleared anyway so that the reads below are plain reads.
  const int flags = ::fcntl(f.fd, F_GETFL);
  if (flags >= 0) ::fcntl(f.fd, F_SETFL, flags & ~O_NONBLOCK);
  std::string text;
  text.resize(st.st_size > 0 ? static_cast<std::size_t>(st.st_size) : 4096);
  std::size_t got = 0;
  for (;;) {
    if (got == text.size()) {
      if (got > maxBytes) break;
      text.resize(std::min(std::max(text.size() * 2, std::size_t{4096}), maxBytes + 1));
    }
    const ssize_t n = ::read(f.fd, text.data() + got, text.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      throw Error("cannot read " + quotedPath(path) + ": " + std::strerror(e));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  if (got > maxBytes)
    throw ParamError(path, bound + " (the " + what + ")",
                     "more than " + std::to_string(maxBytes) + " bytes",
                     "found while reading: the file grew, or its size was not known");
  text.resize(got);
  return text;
}

}  // namespace fivebar
