#include "core/link/heartbeat_negotiation.hpp"

#include <algorithm>

namespace fivebar::link {

HeartbeatTiming negotiateHeartbeat(std::uint32_t proposedPeriodMs,
                                   std::uint32_t proposedTimeoutMs) {
  HeartbeatTiming timing;
  timing.periodMs = std::clamp(proposedPeriodMs, kMinHeartbeatPeriodMs, kMaxHeartbeatPeriodMs);
  const std::uint32_t minTimeout = std::max(3 * timing.periodMs, kMinWatchdogTimeoutMs);
  timing.timeoutMs = std::clamp(proposedTimeoutMs, minTimeout, kMaxWatchdogTimeoutMs);
  return timing;
}

}  // namespace fivebar::link
