#pragma once
// The one writer of every file the project writes (parameter files, exports, traces, metrics,
// sweep and compare outputs, the studio's saves, exports, autosave and recordings), and the
// checks of standard output.
//
// A file is replaced atomically in the full sense:
//  - through a symbolic link (or a chain of them) the file the link points to is written and the
//    link is kept; a dangling link creates the file it names;
//  - an existing target keeps its mode (and its owner and group where the process may set them);
//  - an existing target without write permission is refused with the system's reason
//    ("Permission denied", EACCES), also for root: a target that has no write bit at all
//    (chmod a-w) is refused explicitly, since root's access(2) would let it through;
//  - a target that is not a regular file (directory, device node, FIFO, socket) is refused, and
//    so is a target that is one of the command's inputs (the same device and inode: the file
//    itself, a hard link or a symlink to it); both are refusals of bad input (WriteRefused, a
//    ParamError: exit 2 in the command line tools) raised by open(), before anything is written;
//  - the data goes to an unnamed temporary file in the target's directory (O_TMPFILE), which is
//    linked in at commit(): directly when the target does not exist, else under a short unique
//    name (".fbtmp-<pid>-<random>", well under NAME_MAX for any target name) renamed over the
//    target. Where the file system has no O_TMPFILE, the temporary is created under that short
//    name from the start; temporaries of that prefix whose process is gone (and that belong to
//    this user) are removed by the next open() in the same directory (the environment variable
//    FIVEBAR_ATOMIC_NO_TMPFILE=1 forces this path, for its tests). Killed at any point
//    (SIGKILL included), the target is either the old file or the new one, and an O_TMPFILE
//    temporary never appears in the directory at all;
//  - every write, fsync and close is checked; a failure throws FileError naming the target and
//    the system's reason (strerror), and the old file stays as it was.
//
// The names "-", "/dev/stdout", "/dev/fd/1" and "/proc/self/fd/1" mean standard output: the
// bytes are written to fd 1 (std::cout and C stdout are flushed first, so the order of output is
// kept), every write is checked, and commit() flushes; nothing is atomic there. A caller that
// does not want a file on stdout checks isStdoutName() itself.
//
// Streaming use (a trace written row by row during a run):
//
//   AtomicFile f(path, {paramsPath, scenarioPath});  // refusals happen here, before the run
//   for (...) f.write(row);                          // buffered, each flush checked
//   f.commit();                                      // the target appears, complete
//
// Leaving the scope without commit() (an exception, an error) discards the temporary: the old
// file is untouched. Not thread-safe (one writer per object).

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.hpp"

namespace fivebar {

/// A system call on a file failed (write, fsync, close, rename, open of the temporary...).
/// what(): "cannot write PATH: REASON" with REASON = strerror(code()). Exit 1 in the tools.
class FileError : public Error {
 public:
  FileError(const std::string& action, const std::string& path, int code);
  int code() const { return code_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int code_;
};

/// A target refused before writing: not a regular file, or one of the command's inputs.
/// A ParamError (field = the path as given), so the tools exit 2 with the message.
class WriteRefused : public ParamError {
 public:
  WriteRefused(const std::string& path, const std::string& expected, const std::string& got);
};

class AtomicFile {
 public:
  AtomicFile();
  /// open(path, inputsToProtect).
  explicit AtomicFile(const std::string& path,
                      const std::vector<std::string>& inputsToProtect = {});
  /// Discards an uncommitted file (the target stays as it was). Never throws.
  ~AtomicFile();
  AtomicFile(AtomicFile&&) noexcept;
  AtomicFile& operator=(AtomicFile&&) noexcept;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Checks the target and creates the temporary. inputsToProtect: the paths the command reads
  /// (empty strings, "-" and names that do not exist are ignored); a target that is the same
  /// file as one of them is refused. Throws WriteRefused (not regular, an input), FileError
  /// (permission, a missing directory, the temporary cannot be created). An open object is
  /// aborted first.
  void open(const std::string& path, const std::vector<std::string>& inputsToProtect = {});
  /// Appends bytes (buffered; a full buffer is written out and checked). Throws FileError; the
  /// object is then aborted.
  void write(std::string_view bytes);
  /// Writes out the buffer, fsyncs, sets the mode, links the file in over the target, fsyncs the
  /// directory. After commit() the object is closed. Throws FileError (the old file is kept).
  void commit();
  /// Discards what was written (the target stays as it was). Never throws.
  void abort() noexcept;

  bool isOpen() const;
  /// True when the path means standard output.
  bool toStdout() const;
  /// The path as given to open().
  const std::string& path() const;
  /// The file that is replaced: the path with symbolic links followed.
  const std::string& target() const;
  /// Bytes given to write() since open().
  std::uint64_t bytesWritten() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// Writes bytes atomically to path (AtomicFile: open, write, commit).
void writeFileAtomic(const std::string& path, std::string_view bytes,
                     const std::vector<std::string>& inputsToProtect = {});

/// "-", "/dev/stdout", "/dev/fd/1", "/proc/self/fd/1".
bool isStdoutName(const std::string& path);

/// Flushes std::cout and C stdout; throws FileError("cannot write", "standard output", errno)
/// when a write to standard output failed now or earlier (a full disk, > /dev/full).
void flushStdout();

/// Installs (once per process) a check that runs when the program exits normally (return from
/// main, exit()): it flushes standard output as flushStdout() does, closes fd 1 (a deferred
/// error shows at close on some file systems) and, when either fails, prints
/// "PROGRAM: failed: cannot write standard output: REASON" to stderr and ends the process with
/// exit code 1. Call it first thing in main. It also routes std::cout through a checked buffer
/// of its own (so the reason of a failure earlier in the run is kept, not lost in errno).
void checkStdoutAtExit(const char* program);

}  // namespace fivebar
