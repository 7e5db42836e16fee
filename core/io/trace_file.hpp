#pragma once
// A trace as a CSV file (one header line, one row per controller sample, full precision).

#include <string>
#include <vector>

#include "core/io/atomic_file.hpp"
#include "core/sim/trace.hpp"

namespace fivebar {

/// Writes tr.csv() atomically (writeFileAtomic; a target that is one of inputsToProtect is
/// refused).
void writeTraceCsv(const std::string& path, const Trace& tr,
                   const std::vector<std::string>& inputsToProtect = {});

/// A trace CSV written row by row as a run produces them (`fivebar run --trace`), so that no
/// trace is held in memory: the rows are formatted into a buffer of bounded size that streams
/// through the one atomic writer (atomic_file.hpp: an unnamed temporary beside the target,
/// symlinks and modes kept, non-regular targets and the command's inputs refused); commit()
/// makes it the target. Destroyed without commit() (a failed or refused run) it leaves the
/// target as it was and nothing behind. The bytes are those of writeTraceCsv for the same rows.
/// Every write is checked: a failure throws FileError with the system's reason.
class TraceCsvWriter {
 public:
  /// Opens the temporary (the target is checked here, before any row) and starts the header.
  explicit TraceCsvWriter(const std::string& path,
                          const std::vector<std::string>& inputsToProtect = {});
  TraceCsvWriter(const TraceCsvWriter&) = delete;
  TraceCsvWriter& operator=(const TraceCsvWriter&) = delete;
  void row(const Trace::Row& r);
  void commit();
  long rows() const { return rows_; }

 private:
  std::string path_;
  AtomicFile file_;
  std::string buf_;
  long rows_ = 0;
};

}  // namespace fivebar
