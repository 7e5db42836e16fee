#pragma once
// Detection of lost telemetry rows from their row sequence numbers. The controller never
// blocks its loop on a slow client: when its send queue is full it drops rows, and the client
// sees the gap here. Row sequence numbers restart at 0 with every SUBSCRIBED.

#include <cstdint>
#include <optional>

#include "core/link/telemetry_messages.hpp"

namespace fivebar::link {

struct TelemetryGap {
  /// The row sequence number that was due.
  std::uint64_t expected = 0;
  /// The first row sequence number of the frame that came.
  std::uint64_t received = 0;
  /// Rows missing between them (0 when the frame went backwards).
  std::uint64_t lost = 0;
  /// The frame started before the expected row (repeated or reordered rows: a sender bug).
  bool backwards = false;

  bool operator==(const TelemetryGap&) const = default;
};

class TelemetryGapDetector {
 public:
  /// After SUBSCRIBED: the next row due is 0 and the counters restart.
  void reset();
  /// Checks a frame of rowCount rows starting at firstRowSeq; a gap, or nullopt if in order.
  std::optional<TelemetryGap> observe(std::uint64_t firstRowSeq, std::uint16_t rowCount);
  std::optional<TelemetryGap> observe(const Telemetry& frame);

  std::uint64_t expected() const { return expected_; }
  std::uint64_t rowsReceived() const { return received_; }
  std::uint64_t rowsLost() const { return lost_; }
  std::uint64_t gaps() const { return gaps_; }

 private:
  std::uint64_t expected_ = 0;
  std::uint64_t received_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t gaps_ = 0;
};

}  // namespace fivebar::link
