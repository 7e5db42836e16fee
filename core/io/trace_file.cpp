#include "core/io/trace_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"

namespace fivebar {
namespace {

constexpr std::size_t kFlushBytes = std::size_t{1} << 20;  // the buffer goes out at 1 MiB

}  // namespace

void writeTraceCsv(const std::string& path, const Trace& tr) {
  writeFileAtomic(path, tr.csv());
}

TraceCsvWriter::TraceCsvWriter(const std::string& path)
    : path_(path), tmp_(path + ".tmp-" + std::to_string(::getpid())) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error("cannot write " + tmp_ + ": " + std::strerror(errno));
  buf_.reserve(kFlushBytes + 4096);
  buf_ = traceCsvHeader();
}

TraceCsvWriter::~TraceCsvWriter() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(tmp_.c_str());
}

void TraceCsvWriter::fail(const std::string& what) {
  const std::string reason = std::strerror(errno);
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  throw Error(what + " " + tmp_ + ": " + reason);
}

void TraceCsvWriter::flush() {
  std::size_t off = 0;
  while (off < buf_.size()) {
    const ssize_t n = ::write(fd_, buf_.data() + off, buf_.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      fail("write failed:");
    }
    off += static_cast<std::size_t>(n);
  }
  buf_.clear();
}

void TraceCsvWriter::row(const Trace::Row& r) {
  if (fd_ < 0) throw Error("trace file " + path_ + " is closed");
  appendTraceCsvRow(buf_, r);
  ++rows_;
  if (buf_.size() >= kFlushBytes) flush();
}

void TraceCsvWriter::commit() {
  if (fd_ < 0) throw Error("trace file " + path_ + " is closed");
  flush();
  if (::fsync(fd_) != 0) fail("cannot flush");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("cannot close");
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp_.c_str());
    throw Error("cannot rename " + tmp_ + " to " + path_ + ": " + reason);
  }
  committed_ = true;
}

}  // namespace fivebar
