#include <gtest/gtest.h>

#include "core/link/error_budget.hpp"
#include "core/link/heartbeat_negotiation.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link {
namespace {

TEST(LinkHeartbeatNegotiation, DefaultsAreKept) {
  EXPECT_EQ(negotiateHeartbeat(kDefaultHeartbeatPeriodMs, kDefaultWatchdogTimeoutMs),
            (HeartbeatTiming{100, 500}));
}

TEST(LinkHeartbeatNegotiation, ProposalsAreClamped) {
  EXPECT_EQ(negotiateHeartbeat(1, 1), (HeartbeatTiming{20, 100}));
  EXPECT_EQ(negotiateHeartbeat(50, 60), (HeartbeatTiming{50, 150}));
  EXPECT_EQ(negotiateHeartbeat(5000, 60000), (HeartbeatTiming{1000, 10000}));
  EXPECT_EQ(negotiateHeartbeat(400, 900), (HeartbeatTiming{400, 1200}));
}

TEST(LinkErrorBudget, FifthErrorWithinTenSecondsCloses) {
  ErrorBudget budget;
  const auto t0 = ErrorBudget::Clock::time_point{};
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(budget.record(t0 + std::chrono::seconds(2 * i)));
  }
  EXPECT_TRUE(budget.record(t0 + std::chrono::milliseconds(9999)));
}

TEST(LinkErrorBudget, OldErrorsExpire) {
  ErrorBudget budget;
  const auto t0 = ErrorBudget::Clock::time_point{};
  for (int i = 0; i < 20; ++i) {
    EXPECT_FALSE(budget.record(t0 + std::chrono::seconds(3 * i))) << i;
  }
  EXPECT_LE(budget.recent(), 4u);
}

TEST(LinkProtocol, DirectionsAndHandshakePhase) {
  EXPECT_EQ(messageDirection(MessageType::kHello), Direction::kClientToServer);
  EXPECT_EQ(messageDirection(MessageType::kTelemetry), Direction::kServerToClient);
  EXPECT_EQ(messageDirection(MessageType::kHeartbeat), Direction::kBoth);
  EXPECT_TRUE(allowedDuringHandshake(MessageType::kAuthResponse));
  EXPECT_TRUE(allowedDuringHandshake(MessageType::kError));
  EXPECT_FALSE(allowedDuringHandshake(MessageType::kHeartbeat));
  EXPECT_FALSE(allowedDuringHandshake(MessageType::kSetParams));
  EXPECT_EQ(kMaxPayloadSize, 1048556u);
}

}  // namespace
}  // namespace fivebar::link
