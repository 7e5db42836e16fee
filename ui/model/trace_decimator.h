#pragma once
// Long traces decimated for drawing, as the run streams: the rows are grouped into equal spans
// of time (the pixel columns of the widest plot); of each span only the rows that hold an
// extreme are kept: the first and the last row, and for every column a row where it is smallest
// and one where it is largest (each row once, in time order). Every kept row is a real sample,
// so plots of one column against another (the workspace path, the velocity locus) stay on the
// path, and for every column the minimum and maximum of each span are kept exactly: a curve
// drawn through the kept rows covers, pixel column by pixel column, the same values as the
// curve of the whole trace (the min/max envelope). State: one span's rows, never the trace.
//
// Short runs are not decimated (drawn exactly as they are): only a run of more than
// kDecimateAbove samples, kDecimateAbove / kColumns = 16 samples per pixel column.

#include <cstddef>
#include <vector>

#include "core/sim/trace.hpp"

namespace fivebar::ui {

class TraceDecimator {
 public:
  /// Spans ("pixel columns") of the whole time axis: more than any plot is wide.
  static constexpr int kColumns = 4096;
  /// Runs of at most this many samples are kept whole.
  static constexpr long kDecimateAbove = 16L * kColumns;
  /// Whether a run of `samples` rows is drawn decimated.
  static bool decimates(long samples) { return samples > kDecimateAbove; }

  /// Rows of times in [t0, t1] into `columns` equal spans (rows outside go to the first or the
  /// last span).
  TraceDecimator(double t0, double t1, int columns = kColumns);

  /// The next row (rows in time order).
  void add(const Trace::Row& row);
  void add(const Trace& chunk) {
    for (const Trace::Row& r : chunk.rows) add(r);
  }
  /// The rows kept so far, the open span included; the decimator is empty afterwards.
  Trace finish();
  /// Rows given so far.
  long rowsSeen() const { return seen_; }
  /// Rows kept so far (closed spans only).
  std::size_t rowsKept() const { return out_.rows.size(); }

 private:
  int columnOf(double t) const;
  void flush();

  double t0_, scale_;
  int columns_;
  int span_ = -1;                 ///< the open span
  std::vector<Trace::Row> rows_;  ///< its rows (bounded by the run's length / columns)
  std::vector<int> lo_, hi_;      ///< per trace column: index in rows_ of its min and max
  std::vector<int> keep_;         ///< scratch: the indices kept from a span
  Trace out_;
  long seen_ = 0;
};

}  // namespace fivebar::ui
