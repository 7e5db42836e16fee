#include "core/io/atomic_file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <random>
#include <streambuf>

namespace fivebar {

namespace {

constexpr const char* kTempPrefix = ".fbtmp-";
constexpr std::size_t kBufferSize = 1 << 20;
constexpr int kMaxSymlinks = 40;  // as the kernel's MAXSYMLINKS

std::string reasonOf(int code) {
  return code == 0 ? std::string("a write failed earlier (the reason was not kept)")
                   : std::string(std::strerror(code));
}

/// Writes all of [data, data + n) to fd; returns 0 or the errno of the failure.
int writeAll(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (w == 0) return EIO;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return 0;
}

std::string dirOf(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

/// The path with every symbolic link of its last component followed (the directories above
/// are left to the kernel). A name that does not exist is returned as it is (a dangling link's
/// target is then created). Throws FileError for a loop or an lstat failure other than ENOENT.
std::string followLinks(const std::string& path) {
  std::string cur = path;
  for (int i = 0; i <= kMaxSymlinks; ++i) {
    struct stat st {};
    if (::lstat(cur.c_str(), &st) != 0) {
      if (errno == ENOENT) return cur;
      throw FileError("cannot write", path, errno);
    }
    if (!S_ISLNK(st.st_mode)) return cur;
    std::string link(static_cast<std::size_t>(st.st_size > 0 ? st.st_size : 255) + 1, '\0');
    for (;;) {
      const ssize_t n = ::readlink(cur.c_str(), link.data(), link.size());
      if (n < 0) throw FileError("cannot write", path, errno);
      if (static_cast<std::size_t>(n) < link.size()) {
        link.resize(static_cast<std::size_t>(n));
        break;
      }
      link.resize(link.size() * 2);
    }
    cur = (!link.empty() && link[0] == '/') ? link : dirOf(cur) + "/" + link;
  }
  throw FileError("cannot write", path, ELOOP);
}

std::string kindOf(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

std::string randomSuffix() {
  static thread_local std::mt19937_64 rng{std::random_device{}() ^
                                          (static_cast<std::uint64_t>(::getpid()) << 32)};
  static constexpr char kChars[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  std::string s(8, 'x');
  for (char& c : s) c = kChars[rng() % (sizeof kChars - 1)];
  return s;
}

/// ".fbtmp-<pid>-<random>" in dir.
std::string tempName(const std::string& dir) {
  return dir + "/" + kTempPrefix + std::to_string(::getpid()) + "-" + randomSuffix();
}

/// Removes the temporaries of this program in dir whose process is gone and that belong to this
/// user (left by a process killed between creating and renaming them). Best effort.
void removeStaleTemporaries(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  const std::size_t prefixLen = std::strlen(kTempPrefix);
  while (const dirent* e = ::readdir(d)) {
    const char* name = e->d_name;
    if (std::strncmp(name, kTempPrefix, prefixLen) != 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(name + prefixLen, &end, 10);
    if (pid <= 0 || !end || *end != '-') continue;
    if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    const std::string full = dir + "/" + name;
    struct stat st {};
    if (::lstat(full.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_uid != ::geteuid())
      continue;
    ::unlink(full.c_str());
  }
  ::closedir(d);
}

void fsyncDirectory(const std::string& dir) {
  const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (d < 0) return;
  ::fsync(d);  // durability of the new name; some file systems refuse it (EINVAL): no matter
  ::close(d);
}

}  // namespace

FileError::FileError(const std::string& action, const std::string& path, int code)
    : Error(action + " " + path + ": " + reasonOf(code)), path_(path), code_(code) {}

WriteRefused::WriteRefused(const std::string& path, const std::string& expected,
                           const std::string& got)
    : ParamError(path, expected, got) {}

bool isStdoutName(const std::string& path) {
  return path == "-" || path == "/dev/stdout" || path == "/dev/fd/1" || path == "/proc/self/fd/1";
}

// ---------------------------------------------------------------- AtomicFile

struct AtomicFile::State {
  std::string path, target, dir;
  std::string tempPath;  ///< the named temporary (fallback), empty with O_TMPFILE
  int fd = -1;
  bool toStdout = false, unnamed = false, existed = false;
  std::string buffer;
  std::uint64_t written = 0;
};

AtomicFile::AtomicFile() = default;
AtomicFile::AtomicFile(const std::string& path, const std::vector<std::string>& inputsToProtect) {
  open(path, inputsToProtect);
}
AtomicFile::~AtomicFile() {
  abort();
}
AtomicFile::AtomicFile(AtomicFile&&) noexcept = default;
AtomicFile& AtomicFile::operator=(AtomicFile&& o) noexcept {
  if (this != &o) {
    abort();
    s_ = std::move(o.s_);
  }
  return *this;
}

bool AtomicFile::isOpen() const {
  return s_ != nullptr;
}
bool AtomicFile::toStdout() const {
  return s_ && s_->toStdout;
}
const std::string& AtomicFile::path() const {
  static const std::string none;
  return s_ ? s_->path : none;
}
const std::string& AtomicFile::target() const {
  static const std::string none;
  return s_ ? s_->target : none;
}
std::uint64_t AtomicFile::bytesWritten() const {
  return s_ ? s_->written : 0;
}

void AtomicFile::open(const std::string& path, const std::vector<std::string>& inputsToProtect) {
  abort();
  if (path.empty()) throw WriteRefused("output file", "a file name", "an empty name");
  auto s = std::make_unique<State>();
  s->path = path;
  s->buffer.reserve(kBufferSize);
  if (isStdoutName(path)) {
    flushStdout();  // what was printed before comes first
    s->toStdout = true;
    s->target = path;
    s->fd = STDOUT_FILENO;
    s_ = std::move(s);
    return;
  }

  s->target = followLinks(path);
  s->dir = dirOf(s->target);
  struct stat st {};
  if (::stat(s->target.c_str(), &st) == 0) {
    s->existed = true;
    if (!S_ISREG(st.st_mode))
      throw WriteRefused(path, "a regular file or a new file name (- for standard output)",
                         kindOf(st.st_mode));
    for (const std::string& in : inputsToProtect) {
      if (in.empty() || isStdoutName(in)) continue;
      struct stat is {};
      if (::stat(in.c_str(), &is) == 0 && is.st_dev == st.st_dev && is.st_ino == st.st_ino)
        throw WriteRefused(path, "a file other than the command's inputs",
                           "the input " + in + " (the same file)");
    }
    // Replacing by rename needs only the directory's permission: the file's own is checked
    // here, so that a read-only file stays read-only. Root passes access(2) for any mode, so a
    // file without any write bit is refused explicitly.
    if ((st.st_mode & (S_IWUSR | S_IWGRP | S_IWOTH)) == 0)
      throw FileError("cannot write", path, EACCES);
    if (::faccessat(AT_FDCWD, s->target.c_str(), W_OK, AT_EACCESS) != 0)
      throw FileError("cannot write", path, errno);
  } else if (errno != ENOENT) {
    throw FileError("cannot write", path, errno);
  }

  removeStaleTemporaries(s->dir);
#ifdef O_TMPFILE
  const char* noTmpfileEnv = std::getenv("FIVEBAR_ATOMIC_NO_TMPFILE");
  const bool noTmpfile = noTmpfileEnv && *noTmpfileEnv && std::strcmp(noTmpfileEnv, "0") != 0;
  if (!noTmpfile) s->fd = ::open(s->dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
  if (s->fd >= 0) {
    // linkat() through /proc/self/fd needs /proc; without it, use a named temporary.
    const std::string proc = "/proc/self/fd/" + std::to_string(s->fd);
    if (::access(proc.c_str(), F_OK) == 0) {
      s->unnamed = true;
    } else {
      ::close(s->fd);
      s->fd = -1;
    }
  } else if (!noTmpfile && errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL &&
             errno != ENOSYS) {
    throw FileError("cannot create a temporary file in the directory of", path, errno);
  }
#endif
  if (s->fd < 0) {
    for (int attempt = 0; attempt < 100 && s->fd < 0; ++attempt) {
      s->tempPath = tempName(s->dir);
      s->fd = ::open(s->tempPath.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (s->fd < 0 && errno != EEXIST)
        throw FileError("cannot create a temporary file in the directory of", path, errno);
    }
    if (s->fd < 0)
      throw FileError("cannot create a temporary file in the directory of", path, EEXIST);
  }
  s_ = std::move(s);
  if (s_->existed) {
    // The owner where the process may set it (root; the same user keeps it anyway), then the
    // mode; set-id bits only when the owner is the old one.
    mode_t mode = st.st_mode & 07777;
    if (::fchown(s_->fd, st.st_uid, st.st_gid) != 0)
      mode &= ~static_cast<mode_t>(S_ISUID | S_ISGID);
    if (::fchmod(s_->fd, mode) != 0) {
      const int e = errno;
      abort();
      throw FileError("cannot set the mode of", path, e);
    }
  }
}

void AtomicFile::write(std::string_view bytes) {
  if (!s_) throw Error("AtomicFile::write: no file is open");
  State& s = *s_;
  s.written += bytes.size();
  if (s.buffer.size() + bytes.size() <= kBufferSize) {
    s.buffer.append(bytes);
    return;
  }
  int e = writeAll(s.fd, s.buffer.data(), s.buffer.size());
  s.buffer.clear();
  if (e == 0) {
    if (bytes.size() >= kBufferSize)
      e = writeAll(s.fd, bytes.data(), bytes.size());
    else
      s.buffer.append(bytes);
  }
  if (e != 0) {
    const std::string path = s.path;
    abort();
    throw FileError("cannot write", path, e);
  }
}

void AtomicFile::commit() {
  if (!s_) throw Error("AtomicFile::commit: no file is open");
  State& s = *s_;
  auto fail = [&](const char* action, int e) {
    const std::string path = s.path;
    abort();
    throw FileError(action, path, e);
  };
  if (int e = writeAll(s.fd, s.buffer.data(), s.buffer.size()); e != 0) fail("cannot write", e);
  s.buffer.clear();
  if (s.toStdout) {
    s_.reset();
    return;
  }
  if (::fsync(s.fd) != 0) fail("cannot write", errno);
  // The target may have changed during a long write: never rename over a non-regular file.
  struct stat st {};
  if (::lstat(s.target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    const std::string path = s.path;
    abort();
    throw WriteRefused(path, "a regular file or a new file name", kindOf(st.st_mode) + " by now");
  }
  if (s.unnamed) {
    const std::string proc = "/proc/self/fd/" + std::to_string(s.fd);
    bool linked = false;
    if (!s.existed) {
      if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, s.target.c_str(), AT_SYMLINK_FOLLOW) == 0)
        linked = true;
      else if (errno != EEXIST)
        fail("cannot write", errno);
    }
    if (linked) {
      const int fd = s.fd;
      s.fd = -1;
      if (::close(fd) != 0) {
        const int e = errno;
        ::unlink(s.target.c_str());
        fail("cannot write", e);
      }
      fsyncDirectory(s.dir);
      s_.reset();
      return;
    }
    for (int attempt = 0;; ++attempt) {
      s.tempPath = tempName(s.dir);
      if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, s.tempPath.c_str(), AT_SYMLINK_FOLLOW) == 0)
        break;
      const int e = errno;
      s.tempPath.clear();
      if (e != EEXIST || attempt >= 100) fail("cannot write", e);
    }
    s.unnamed = false;  // from here on a named temporary, removed by abort()
  }
  {
    const int fd = s.fd;
    s.fd = -1;
    if (::close(fd) != 0) fail("cannot write", errno);
  }
  if (::rename(s.tempPath.c_str(), s.target.c_str()) != 0) fail("cannot replace", errno);
  s.tempPath.clear();
  fsyncDirectory(s.dir);
  s_.reset();
}

void AtomicFile::abort() noexcept {
  if (!s_) return;
  State& s = *s_;
  if (!s.toStdout) {
    if (s.fd >= 0) ::close(s.fd);
    if (!s.tempPath.empty()) ::unlink(s.tempPath.c_str());
  }
  s_.reset();
}

void writeFileAtomic(const std::string& path, std::string_view bytes,
                     const std::vector<std::string>& inputsToProtect) {
  AtomicFile f(path, inputsToProtect);
  f.write(bytes);
  f.commit();
}

// ---------------------------------------------------------------- standard output

namespace {

/// std::cout's buffer after checkStdoutAtExit(): writes to fd 1, keeps the first failure's
/// errno (glibc's stdio drops both the buffer and the reason after a failed write).
class CheckedStdoutBuf : public std::streambuf {
 public:
  CheckedStdoutBuf() { setp(buf_, buf_ + sizeof buf_); }
  int error() const { return error_; }
  bool failed() const { return failed_; }

 protected:
  int_type overflow(int_type c) override {
    if (drain() != 0) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain(); }

 private:
  int drain() {
    const std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    setp(buf_, buf_ + sizeof buf_);
    if (failed_) return -1;
    if (const int e = writeAll(STDOUT_FILENO, buf_, n); e != 0) {
      failed_ = true;
      error_ = e;
      return -1;
    }
    return 0;
  }
  char buf_[1 << 16];
  int error_ = 0;
  bool failed_ = false;
};

CheckedStdoutBuf* gCheckedStdout = nullptr;  // never destroyed: std::cout outlives main
const char* gProgram = "fivebar";

void stdoutCheckAtExit() {
  try {
    flushStdout();
    // A file system may report a failed write only at close (NFS, quotas). What might still
    // be printed after this (by static destructors) has nowhere to go, which is no loss.
    if (::close(STDOUT_FILENO) != 0 && errno != EBADF && errno != EINTR)
      throw FileError("cannot write", "standard output", errno);
  } catch (const FileError& e) {
    std::fprintf(stderr, "%s: failed: %s\n", gProgram, e.what());
    std::fflush(stderr);
    ::_exit(1);
  }
}

}  // namespace

void flushStdout() {
  std::cout.flush();
  if (gCheckedStdout && gCheckedStdout->failed())
    throw FileError("cannot write", "standard output", gCheckedStdout->error());
  if (!std::cout) throw FileError("cannot write", "standard output", 0);
  errno = 0;
  if (std::fflush(stdout) != 0) throw FileError("cannot write", "standard output", errno);
  if (std::ferror(stdout)) throw FileError("cannot write", "standard output", 0);
}

void checkStdoutAtExit(const char* program) {
  if (gCheckedStdout) return;
  gProgram = program;
  std::cout.flush();
  gCheckedStdout = new CheckedStdoutBuf;
  std::cout.rdbuf(gCheckedStdout);
  std::atexit(stdoutCheckAtExit);
}

}  // namespace fivebar
