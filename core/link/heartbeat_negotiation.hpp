#pragma once
// The server's choice of heartbeat period and watchdog timeout from what HELLO proposed
// (docs/link-protocol.md, section 7): P' = clamp(P, 20, 1000) ms,
// W' = clamp(W, max(3 P', 100), 10000) ms. WELCOME announces P' and W'.

#include <cstdint>

namespace fivebar::link {

inline constexpr std::uint32_t kMinHeartbeatPeriodMs = 20;
inline constexpr std::uint32_t kMaxHeartbeatPeriodMs = 1000;
inline constexpr std::uint32_t kMinWatchdogTimeoutMs = 100;
inline constexpr std::uint32_t kMaxWatchdogTimeoutMs = 10000;

struct HeartbeatTiming {
  std::uint32_t periodMs = 0;
  std::uint32_t timeoutMs = 0;

  bool operator==(const HeartbeatTiming&) const = default;
};

HeartbeatTiming negotiateHeartbeat(std::uint32_t proposedPeriodMs, std::uint32_t proposedTimeoutMs);

}  // namespace fivebar::link
