#pragma once
// One row per controller sample. The first 21 columns are the engine's interface (issue: the
// trace CSV): t, x_ref, y_ref, vx_ref, vy_ref, ax_ref, ay_ref, x, y, vx, vy, u_x, u_y, v_x,
// v_y, d, q1, q2, tau1, tau2, k. Further columns follow them.

#include <array>
#include <string>
#include <vector>

namespace fivebar {

enum Col : int {
  kT,
  kXref,
  kYref,
  kVxRef,
  kVyRef,
  kAxRef,
  kAyRef,
  kX,
  kY,
  kVx,
  kVy,
  kUx,
  kUy,
  kVxSat,
  kVySat,
  kD,
  kQ1,
  kQ2,
  kTau1,
  kTau2,
  kK,
  // extras
  kUmaxX,
  kUmaxY,
  kDLat,
  kGammaX,
  kGammaY,
  kLoopGap,
  kSegment,
  kPart,
  kSdot,  ///< the governor's path speed (1 without the governor; docs/governor.md)
  kNumCols
};

const std::array<const char*, kNumCols>& traceColumnNames();

struct Trace;
/// The CSV header line (column names, '\n'-terminated), as Trace::csv() starts.
std::string traceCsvHeader();
/// Appends one row as a CSV line, as Trace::csv() writes it (full double precision; k,
/// segment and part as integers): a streamed trace file is the same bytes as csv().
void appendTraceCsvRow(std::string& out, const std::array<double, kNumCols>& row);

struct Trace {
  using Row = std::array<double, kNumCols>;
  std::vector<Row> rows;
  std::vector<double> column(int c) const;
  size_t size() const { return rows.size(); }
  /// CSV with a header line; full double precision.
  std::string csv() const;
};

}  // namespace fivebar
