#pragma once
// A trace as a CSV file (one header line, one row per controller sample, full precision).

#include <string>

#include "core/sim/trace.hpp"

namespace fivebar {

/// Writes tr.csv() atomically.
void writeTraceCsv(const std::string& path, const Trace& tr);

/// A trace CSV written row by row as a run produces them (`fivebar run --trace`), so that no
/// trace is held in memory: the rows are formatted into a buffer of bounded size that goes to a
/// temporary file beside the target; commit() makes it the target atomically (fsync, rename).
/// Destroyed without commit() (a failed or refused run) it removes the temporary and leaves the
/// target as it was. The bytes are those of writeTraceCsv for the same rows. Every write is
/// checked: a failure throws Error with the system's reason.
class TraceCsvWriter {
 public:
  /// Opens the temporary and writes the header line.
  explicit TraceCsvWriter(const std::string& path);
  ~TraceCsvWriter();
  TraceCsvWriter(const TraceCsvWriter&) = delete;
  TraceCsvWriter& operator=(const TraceCsvWriter&) = delete;
  void row(const Trace::Row& r);
  void commit();
  long rows() const { return rows_; }

 private:
  void flush();
  void fail(const std::string& what);
  std::string path_, tmp_, buf_;
  int fd_ = -1;
  long rows_ = 0;
  bool committed_ = false;
};

}  // namespace fivebar
