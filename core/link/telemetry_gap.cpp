#include "core/link/telemetry_gap.hpp"

#include <algorithm>

namespace fivebar::link {

void TelemetryGapDetector::reset() {
  *this = TelemetryGapDetector();
}

std::optional<TelemetryGap> TelemetryGapDetector::observe(std::uint64_t firstRowSeq,
                                                          std::uint16_t rowCount) {
  std::optional<TelemetryGap> gap;
  if (firstRowSeq > expected_) {
    gap = TelemetryGap{expected_, firstRowSeq, firstRowSeq - expected_, false};
    lost_ += firstRowSeq - expected_;
  } else if (firstRowSeq < expected_) {
    gap = TelemetryGap{expected_, firstRowSeq, 0, true};
  }
  if (gap) {
    ++gaps_;
  }
  received_ += rowCount;
  expected_ = std::max(expected_, firstRowSeq + rowCount);
  return gap;
}

std::optional<TelemetryGap> TelemetryGapDetector::observe(const Telemetry& frame) {
  return observe(frame.firstRowSeq, frame.rowCount);
}

}  // namespace fivebar::link
