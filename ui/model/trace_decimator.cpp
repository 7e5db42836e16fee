#include "ui/model/trace_decimator.h"

#include <algorithm>
#include <cmath>

namespace fivebar::ui {

TraceDecimator::TraceDecimator(double t0, double t1, int columns)
    : t0_(t0), columns_(std::max(1, columns)), lo_(kNumCols, -1), hi_(kNumCols, -1) {
  const double span = t1 - t0;
  scale_ = span > 0 && std::isfinite(span) ? columns_ / span : 0.0;
}

int TraceDecimator::columnOf(double t) const {
  const double c = std::floor((t - t0_) * scale_);
  if (!(c > 0)) return 0;  // also NaN
  return c >= columns_ ? columns_ - 1 : static_cast<int>(c);
}

void TraceDecimator::add(const Trace::Row& row) {
  ++seen_;
  const int c = columnOf(row[kT]);
  if (c != span_) {
    flush();
    span_ = c;
  }
  const int i = static_cast<int>(rows_.size());
  rows_.push_back(row);
  for (int k = 0; k < kNumCols; ++k) {
    const double v = row[static_cast<size_t>(k)];
    if (std::isnan(v)) continue;
    int& lo = lo_[static_cast<size_t>(k)];
    int& hi = hi_[static_cast<size_t>(k)];
    if (lo < 0 || v < rows_[static_cast<size_t>(lo)][static_cast<size_t>(k)]) lo = i;
    if (hi < 0 || v > rows_[static_cast<size_t>(hi)][static_cast<size_t>(k)]) hi = i;
  }
}

void TraceDecimator::flush() {
  if (rows_.empty()) return;
  keep_.clear();
  keep_.push_back(0);
  keep_.push_back(static_cast<int>(rows_.size()) - 1);
  for (int k = 0; k < kNumCols; ++k) {
    if (lo_[static_cast<size_t>(k)] >= 0) keep_.push_back(lo_[static_cast<size_t>(k)]);
    if (hi_[static_cast<size_t>(k)] >= 0) keep_.push_back(hi_[static_cast<size_t>(k)]);
  }
  std::sort(keep_.begin(), keep_.end());
  keep_.erase(std::unique(keep_.begin(), keep_.end()), keep_.end());
  for (const int i : keep_) out_.rows.push_back(rows_[static_cast<size_t>(i)]);
  rows_.clear();  // keeps its capacity: one span's worth
  std::fill(lo_.begin(), lo_.end(), -1);
  std::fill(hi_.begin(), hi_.end(), -1);
}

Trace TraceDecimator::finish() {
  flush();
  span_ = -1;
  seen_ = 0;
  Trace t = std::move(out_);
  out_ = Trace{};
  return t;
}

}  // namespace fivebar::ui
