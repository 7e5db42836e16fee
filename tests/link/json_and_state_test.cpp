#include <gtest/gtest.h>

#include "core/common/sha256.hpp"
#include "core/common/utf8.hpp"
#include "core/link/canonical_json.hpp"
#include "core/link/controller_state.hpp"
#include "core/link/json_text.hpp"
#include "core/link/telemetry_gap.hpp"

namespace fivebar::link {
namespace {

TEST(LinkCanonicalJson, SortsKeysAndDropsWhitespace) {
  Decoded<std::string> c = canonicalJson(R"( { "b" : [1, 2.50, -0.0, 1e21, 1E-7],
      "a" : {"z": true, "y": null}, "s": "\u00e9\n\"" } )");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(
      c.value(),
      "{\"a\":{\"y\":null,\"z\":true},\"b\":[1,2.5,-0.0,1e+21,1e-07],\"s\":\"\xc3\xa9\\n\\\"\"}");
  // Canonical text is a fixed point.
  EXPECT_EQ(canonicalJson(c.value()).value(), c.value());
}

TEST(LinkCanonicalJson, EqualSetsHashEqual) {
  Decoded<std::string> a = parameterSetHash(R"({"kp": 1.5, "ki": 2})");
  Decoded<std::string> b = parameterSetHash("{\"ki\":2,\n\"kp\":1.50}");
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a.value(), b.value());
  EXPECT_EQ(a.value(), sha256Hex(R"({"ki":2,"kp":1.5})"));
  EXPECT_NE(a.value(), parameterSetHash(R"({"kp": 1.5, "ki": 2.0})").value());
}

TEST(LinkCanonicalJson, RejectsWhatIsAmbiguous) {
  EXPECT_EQ(canonicalJson(R"({"a":1,"a":2})").error().message,
            "parameter set: expected unique keys in every object, got \"a\" twice");
  EXPECT_EQ(canonicalJson("[1e400]").error().code, ErrorCode::kBadPayload);
  EXPECT_FALSE(canonicalJson("").ok());
  EXPECT_FALSE(canonicalJson("{} {}").ok());
  EXPECT_FALSE(canonicalJson("{\"a\":NaN}").ok());
  EXPECT_TRUE(canonicalJson(std::string(64, '[') + std::string(64, ']')).ok());
  EXPECT_FALSE(canonicalJson(std::string(65, '[') + std::string(65, ']')).ok());
  EXPECT_FALSE(canonicalJson(std::string(100000, '[')).ok());
}

TEST(LinkUtf8, AcceptsWellFormedAndRejectsTheRest) {
  EXPECT_TRUE(isValidUtf8("plain ascii"));
  EXPECT_TRUE(isValidUtf8("\xc3\xa9 \xe2\x82\xac \xf0\x9f\xa4\x96"));
  EXPECT_FALSE(isValidUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(isValidUtf8("\xed\xa0\x80"));      // surrogate U+D800
  EXPECT_FALSE(isValidUtf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(isValidUtf8("\xe2\x82"));          // truncated
  EXPECT_FALSE(isValidUtf8("\x80"));
}

TEST(LinkControllerState, NamesRoundTrip) {
  for (std::uint8_t raw = 0; raw < 5; ++raw) {
    const auto state = toControllerState(raw);
    ASSERT_TRUE(state.has_value());
    EXPECT_EQ(controllerStateFromName(controllerStateName(*state)), state);
  }
  EXPECT_FALSE(toControllerState(5).has_value());
  EXPECT_EQ(controllerStateName(ControllerState::kSafeHold), "safe_hold");
  EXPECT_EQ(stateReasonName(StateReason::kWatchdogTimeout), "watchdog_timeout");
  EXPECT_FALSE(toStateReason(8).has_value());
}

TEST(LinkControllerState, CommandTransitionsFollowTheTable) {
  using S = ControllerState;
  using T = MessageType;
  EXPECT_EQ(commandTransition(S::kIdle, T::kArm), S::kArmed);
  EXPECT_EQ(commandTransition(S::kArmed, T::kStart), S::kRunning);
  EXPECT_EQ(commandTransition(S::kRunning, T::kStop), S::kArmed);
  EXPECT_EQ(commandTransition(S::kFault, T::kResetFault), S::kIdle);
  for (S s : {S::kIdle, S::kArmed, S::kRunning, S::kSafeHold}) {
    EXPECT_EQ(commandTransition(s, T::kDisarm), S::kIdle);
  }
  EXPECT_EQ(commandTransition(S::kFault, T::kDisarm), S::kFault);
  EXPECT_FALSE(commandTransition(S::kRunning, T::kArm).has_value());
  EXPECT_FALSE(commandTransition(S::kSafeHold, T::kArm).has_value());
  EXPECT_FALSE(commandTransition(S::kSafeHold, T::kStart).has_value());
  EXPECT_FALSE(commandTransition(S::kIdle, T::kStart).has_value());
  EXPECT_FALSE(commandTransition(S::kIdle, T::kResetFault).has_value());
  EXPECT_FALSE(commandTransition(S::kFault, T::kArm).has_value());
  EXPECT_FALSE(commandTransition(S::kIdle, T::kHeartbeat).has_value());
}

TEST(LinkTelemetryGap, InOrderFramesHaveNoGap) {
  TelemetryGapDetector d;
  EXPECT_FALSE(d.observe(0, 10).has_value());
  EXPECT_FALSE(d.observe(10, 1).has_value());
  EXPECT_FALSE(d.observe(11, 100).has_value());
  EXPECT_EQ(d.expected(), 111u);
  EXPECT_EQ(d.rowsReceived(), 111u);
  EXPECT_EQ(d.rowsLost(), 0u);
}

TEST(LinkTelemetryGap, MissingRowsAreCounted) {
  TelemetryGapDetector d;
  d.observe(0, 10);
  const auto gap = d.observe(25, 5);
  ASSERT_TRUE(gap.has_value());
  EXPECT_EQ(*gap, (TelemetryGap{10, 25, 15, false}));
  EXPECT_FALSE(d.observe(30, 5).has_value());
  EXPECT_EQ(d.rowsLost(), 15u);
  EXPECT_EQ(d.gaps(), 1u);
  // A lost first frame after SUBSCRIBED is a gap too.
  d.reset();
  EXPECT_EQ(d.observe(8, 2), (TelemetryGap{0, 8, 8, false}));
}

TEST(LinkTelemetryGap, RepeatedRowsAreFlaggedBackwards) {
  TelemetryGapDetector d;
  d.observe(0, 10);
  const auto gap = d.observe(5, 10);
  ASSERT_TRUE(gap.has_value());
  EXPECT_TRUE(gap->backwards);
  EXPECT_EQ(gap->lost, 0u);
  EXPECT_EQ(d.expected(), 15u);
  EXPECT_FALSE(d.observe(15, 1).has_value());
}

TEST(LinkTelemetryGap, ObservesTelemetryMessages) {
  TelemetryGapDetector d;
  Telemetry t;
  t.columnCount = 1;
  t.rowCount = 4;
  t.values = {1, 2, 3, 4};
  EXPECT_FALSE(d.observe(t).has_value());
  t.firstRowSeq = 8;
  EXPECT_EQ(d.observe(t)->lost, 4u);
}

}  // namespace
}  // namespace fivebar::link
