#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <stdexcept>

#include "core/link/frame_decoder.hpp"
#include "core/link/message.hpp"
#include "sample_messages.hpp"

namespace fivebar::link {
namespace {

Frame singleFrame(const Bytes& bytes) {
  FrameDecoder decoder;
  decoder.feed(bytes);
  auto event = decoder.next();
  EXPECT_TRUE(event.has_value());
  EXPECT_FALSE(decoder.next().has_value());
  EXPECT_EQ(decoder.bufferedBytes(), 0u);
  return std::get<Frame>(*event);
}

Frame frameOf(MessageType type, const Bytes& payload) {
  return Frame{static_cast<std::uint8_t>(type), 0, 1, payload};
}

Frame frameOf(MessageType type, std::string_view payload) {
  return frameOf(type, Bytes(payload.begin(), payload.end()));
}

TEST(LinkMessages, EveryTypeHasASample) {
  std::set<MessageType> types;
  for (const Message& m : test::sampleMessages()) types.insert(messageTypeOf(m));
  EXPECT_EQ(types.size(), std::variant_size_v<Message>);
  for (unsigned raw = 0; raw < 256; ++raw) {
    if (auto type = toMessageType(static_cast<std::uint8_t>(raw))) {
      EXPECT_TRUE(types.count(*type)) << messageTypeName(*type);
      EXPECT_NE(messageTypeName(*type), "UNKNOWN");
    }
  }
}

TEST(LinkMessages, RoundTripOfEveryType) {
  std::uint32_t seq = 100;
  for (const Message& message : test::sampleMessages()) {
    const MessageType type = messageTypeOf(message);
    SCOPED_TRACE(std::string(messageTypeName(type)));
    const Bytes bytes = encodeMessage(message, seq);
    const Frame frame = singleFrame(bytes);
    EXPECT_EQ(frame.type, static_cast<std::uint8_t>(type));
    EXPECT_EQ(frame.sequence, seq);
    Decoded<Message> decoded = decodeMessage(frame);
    ASSERT_TRUE(decoded.ok()) << decoded.error().message;
    EXPECT_EQ(decoded.value(), message);
    EXPECT_EQ(encodeMessage(decoded.value(), seq), bytes);
    ++seq;
  }
}

TEST(LinkMessages, TypedDecodeChecksTheType) {
  const Frame frame = singleFrame(Heartbeat{1, 2}.encode(0));
  Decoded<Heartbeat> ok = Heartbeat::decode(frame);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok.value(), (Heartbeat{1, 2}));
  Decoded<State> wrong = State::decode(frame);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().code, ErrorCode::kUnexpectedMessage);
  EXPECT_EQ(wrong.error().message, "expected a STATE (type 0x26) frame, got HEARTBEAT (type 0x05)");
}

TEST(LinkMessages, UnknownTypeIsReportedNotDecoded) {
  for (std::uint8_t raw : {0x00, 0x08, 0x0f, 0x15, 0x29, 0x34, 0x7f, 0xff}) {
    const Frame frame = singleFrame(encodeFrame(raw, 9, Bytes{1, 2, 3}));
    EXPECT_EQ(frame.type, raw);
    Decoded<Message> decoded = decodeMessage(frame);
    ASSERT_FALSE(decoded.ok());
    EXPECT_EQ(decoded.error().code, ErrorCode::kUnknownType);
    EXPECT_NE(decoded.error().message.find("got type 0x"), std::string::npos);
  }
}

TEST(LinkMessages, FixedLayoutsRejectWrongLengths) {
  struct Case {
    MessageType type;
    std::size_t size;
  };
  for (const Case c : {Case{MessageType::kAuthChallenge, 36}, Case{MessageType::kAuthResponse, 64},
                       Case{MessageType::kHeartbeat, 16}, Case{MessageType::kParamsAccepted, 76},
                       Case{MessageType::kGetParams, 0}, Case{MessageType::kArm, 0},
                       Case{MessageType::kState, 16}, Case{MessageType::kControl, 4},
                       Case{MessageType::kControlState, 12}, Case{MessageType::kSubscribe, 4},
                       Case{MessageType::kSubscribed, 12}, Case{MessageType::kUnsubscribe, 0}}) {
    SCOPED_TRACE(std::string(messageTypeName(c.type)));
    Decoded<Message> longer = decodeMessage(frameOf(c.type, Bytes(c.size + 1, 0)));
    ASSERT_FALSE(longer.ok());
    EXPECT_EQ(longer.error().code, ErrorCode::kBadPayload);
    EXPECT_EQ(longer.error().message, std::string(messageTypeName(c.type)) + " payload: expected " +
                                          std::to_string(c.size) + " bytes, got " +
                                          std::to_string(c.size + 1));
    if (c.size > 0) {
      Decoded<Message> shorter = decodeMessage(frameOf(c.type, Bytes(c.size - 1, 0)));
      ASSERT_FALSE(shorter.ok());
      EXPECT_EQ(shorter.error().code, ErrorCode::kBadPayload);
    }
  }
}

TEST(LinkMessages, EveryTruncatedPayloadIsRejectedWithoutCrash) {
  for (const Message& message : test::sampleMessages()) {
    const Frame frame = singleFrame(encodeMessage(message, 0));
    for (std::size_t n = 0; n < frame.payload.size(); ++n) {
      Frame cut = frame;
      cut.payload.resize(n);
      Decoded<Message> decoded = decodeMessage(cut);
      if (!decoded.ok()) {
        EXPECT_EQ(decoded.error().code, ErrorCode::kBadPayload);
        EXPECT_FALSE(decoded.error().message.empty());
      }
    }
  }
}

TEST(LinkMessages, JsonPayloadErrorsSayWhatWasExpected) {
  auto error = [](MessageType type, std::string_view payload) {
    Decoded<Message> d = decodeMessage(frameOf(type, payload));
    EXPECT_FALSE(d.ok()) << payload;
    return d.ok() ? std::string() : d.error().message;
  };
  EXPECT_EQ(error(MessageType::kHello, R"({"protocol_version":1})"),
            "HELLO payload: field 'client_name' expected, got nothing (the field is missing)");
  EXPECT_EQ(error(MessageType::kHello, R"({"protocol_version":"1","client_name":"a"})"),
            "HELLO payload: field 'protocol_version' expected an integer in [1, 65535], got "
            "string \"1\"");
  EXPECT_EQ(error(MessageType::kHello, R"({"protocol_version":0,"client_name":"a"})"),
            "HELLO payload: field 'protocol_version' expected an integer in [1, 65535], got 0");
  EXPECT_EQ(error(MessageType::kHello, "[1,2]"),
            "HELLO payload: expected a JSON object, got array");
  EXPECT_NE(error(MessageType::kHello, "{\"client_name\":").find("syntax error"),
            std::string::npos);
  EXPECT_EQ(
      error(MessageType::kHello, R"({"protocol_version":1,"client_name":"a","client_name":"b"})"),
      "HELLO payload: expected unique keys in every object, got \"client_name\" twice");
  EXPECT_EQ(error(MessageType::kSetParams, "{\"a\":1e999}"),
            "SET_PARAMS payload: expected a number within the range of a double, got 1e999");
  EXPECT_NE(error(MessageType::kSetParams, "{\"a\":\"\xff\"}").find("syntax error"),
            std::string::npos);
  EXPECT_EQ(error(MessageType::kSetParams, std::string(70, '[') + std::string(70, ']')),
            "SET_PARAMS payload: expected nesting at most 64 deep, got more");
  EXPECT_EQ(error(MessageType::kParamsRejected, R"({"request_seq":1,"violations":[]})"),
            "PARAMS_REJECTED payload: field 'violations' expected an array of 1..256 objects, "
            "got 0 items");
}

TEST(LinkMessages, WelcomeChecksItsFields) {
  Welcome w = test::sampleWelcome();
  w.traceUnits.pop_back();
  ASSERT_TRUE(w.check().has_value());
  EXPECT_EQ(w.check()->message,
            "WELCOME payload: field 'trace_units' expected 22 units (one per trace column), "
            "got 21");
  EXPECT_THROW(w.encode(0), std::invalid_argument);

  w = test::sampleWelcome();
  w.traceColumns[3] = "t";
  EXPECT_EQ(w.check()->message,
            "WELCOME payload: field 'trace_columns' expected unique names, got 't' twice");
  w = test::sampleWelcome();
  w.watchdogTimeoutMs = w.heartbeatPeriodMs;
  EXPECT_TRUE(w.check().has_value());
  w = test::sampleWelcome();
  w.serverProof.reset();
  EXPECT_FALSE(w.check().has_value());
  Decoded<Welcome> d = Welcome::decode(singleFrame(w.encode(2)));
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_FALSE(d.value().serverProof.has_value());

  const Frame frame = singleFrame(test::sampleWelcome().encode(3));
  std::string text(frame.payload.begin(), frame.payload.end());
  const std::string from = "\"state\":\"idle\"";
  text.replace(text.find(from), from.size(), "\"state\":\"sleeping\"");
  Decoded<Message> bad = decodeMessage(frameOf(MessageType::kWelcome, text));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "WELCOME payload: field 'state' expected idle, armed, running, safe_hold or fault, "
            "got 'sleeping'");
}

TEST(LinkMessages, HelloDefaultsHeartbeatWhenAbsent) {
  Decoded<Message> d =
      decodeMessage(frameOf(MessageType::kHello, R"({"protocol_version":1,"client_name":"c"})"));
  ASSERT_TRUE(d.ok()) << d.error().message;
  const Hello& h = std::get<Hello>(d.value());
  EXPECT_EQ(h.heartbeatPeriodMs, kDefaultHeartbeatPeriodMs);
  EXPECT_EQ(h.watchdogTimeoutMs, kDefaultWatchdogTimeoutMs);
}

TEST(LinkMessages, EncodersRefuseWhatDecodersReject) {
  EXPECT_THROW(Hello{}.encode(0), std::invalid_argument);  // empty client name
  EXPECT_THROW((Hello{1, "bad \xff utf-8", 100, 500}.encode(0)), std::invalid_argument);
  EXPECT_THROW((Subscribe{0, 0}.encode(0)), std::invalid_argument);
  EXPECT_THROW((ParamsAccepted{1, 2, "ABC"}.encode(0)), std::invalid_argument);
  EXPECT_THROW(SetParams{"not json"}.encode(0), std::invalid_argument);
  EXPECT_THROW(ParamsRejected{}.encode(0), std::invalid_argument);
  Telemetry t = test::sampleTelemetry();
  t.values.pop_back();
  EXPECT_THROW(t.encode(0), std::invalid_argument);
  EXPECT_THROW(encodeFrame(MessageType::kSetParams, 0, Bytes(kMaxPayloadSize + 1, 0)),
               std::length_error);
  EXPECT_NO_THROW(encodeFrame(MessageType::kSetParams, 0, Bytes(kMaxPayloadSize, 0)));
}

TEST(LinkMessages, ErrorMessageKeepsUnknownCodesAndChecksFatal) {
  Bytes payload = ErrorMessage{ErrorCode::kBusy, true, kNoRequest, "busy"}.encodePayload();
  payload[0] = 0x34;
  payload[1] = 0x12;
  Decoded<Message> d = decodeMessage(frameOf(MessageType::kError, payload));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(static_cast<std::uint16_t>(std::get<ErrorMessage>(d.value()).code), 0x1234);
  EXPECT_EQ(errorCodeName(std::get<ErrorMessage>(d.value()).code), "UNKNOWN_ERROR_CODE");
  payload[2] = 2;
  d = decodeMessage(frameOf(MessageType::kError, payload));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message, "ERROR payload: field 'fatal' expected 0 or 1, got 2");
}

TEST(LinkMessages, StateRejectsUnknownEnumerations) {
  Bytes payload = State{}.encodePayload();
  payload[4] = 9;
  Decoded<Message> d = decodeMessage(frameOf(MessageType::kState, payload));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message,
            "STATE payload: field 'state' expected a controller state 0..4, got 9");
  payload[4] = 0;
  payload[6] = 8;
  d = decodeMessage(frameOf(MessageType::kState, payload));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message, "STATE payload: field 'reason' expected a state reason 0..7, got 8");
}

TEST(LinkMessages, TelemetryLayoutIsCheckedBeforeAllocating) {
  Bytes payload = test::sampleTelemetry().encodePayload();
  payload[8] = 0xff;  // column_count 0x00ff..: the values no longer fit the length
  payload[9] = 0xff;
  Decoded<Message> d = decodeMessage(frameOf(MessageType::kTelemetry, payload));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, ErrorCode::kBadPayload);
  EXPECT_NE(d.error().message.find("rows of 65535 float64"), std::string::npos);

  Telemetry row = test::sampleTelemetry(0, 1);
  const Frame frame = singleFrame(row.encode(5));
  Decoded<Telemetry> t = Telemetry::decode(frame);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t.value().row(0).size(), kTraceColumns.size());
  EXPECT_TRUE(std::isnan(t.value().row(0)[1]));
  EXPECT_TRUE(std::signbit(t.value().row(0)[3]));
}

TEST(LinkMessages, TelemetryOfVersion1AndWithSdotBothDecode) {
  // A TELEMETRY payload as a 1.0/1.1 server writes it, byte by byte: 21 columns, one row.
  Bytes old = {7, 0, 0, 0, 0, 0, 0, 0, 21, 0, 1, 0, 0, 0, 0, 0};
  for (int c = 0; c < 21; ++c) {
    const double v = 0.5 * c;
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof v);
    for (int b = 0; b < 8; ++b) old.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));
  }
  Decoded<Message> d = decodeMessage(frameOf(MessageType::kTelemetry, old));
  ASSERT_TRUE(d.ok()) << d.error().message;
  const auto& v1 = std::get<Telemetry>(d.value());
  EXPECT_EQ(v1.firstRowSeq, 7u);
  ASSERT_EQ(v1.columnCount, kTraceColumnsV1);
  for (std::size_t c = 0; c < kTraceColumnsV1; ++c) EXPECT_EQ(v1.row(0)[c], 0.5 * c);

  // 1.2: the 22 columns of kTraceColumns, sdot the last, round trip bit for bit.
  ASSERT_EQ(kTraceColumns.size(), kTraceColumnsV1 + 1);
  EXPECT_EQ(kTraceColumns.back(), "sdot");
  Telemetry t = test::sampleTelemetry(9, 2);
  ASSERT_EQ(t.columnCount, 22);
  t.values[21] = 0.375;  // row 0's sdot
  t.values[43] = 1.0;    // row 1's
  d = decodeMessage(singleFrame(t.encode(11)));
  ASSERT_TRUE(d.ok()) << d.error().message;
  const auto& v2 = std::get<Telemetry>(d.value());
  EXPECT_EQ(v2, t);
  EXPECT_EQ(v2.row(0)[21], 0.375);
  EXPECT_EQ(v2.row(1)[21], 1.0);

  // WELCOME lists the columns a session gets: 21 (1.1) or 22 (1.2); both decode.
  for (const std::size_t n : {kTraceColumnsV1, kTraceColumns.size()}) {
    Welcome w = test::sampleWelcome();
    w.traceColumns.resize(n);
    w.traceUnits.resize(n);
    w.protocolMinor = n == kTraceColumnsV1 ? 1 : 2;
    Decoded<Message> dw = decodeMessage(singleFrame(w.encode(3)));
    ASSERT_TRUE(dw.ok()) << dw.error().message;
    EXPECT_EQ(std::get<Welcome>(dw.value()).traceColumns, w.traceColumns);
  }
}

TEST(LinkMessages, FullRateTelemetryFitsTheFrameLimit) {
  Telemetry t;
  t.columnCount = static_cast<std::uint16_t>(kTraceColumns.size());
  t.rowCount = kMaxTelemetryRows;
  t.values.assign(std::size_t{t.columnCount} * t.rowCount, 1.0);
  const Bytes bytes = t.encode(0);
  EXPECT_LE(bytes.size(), kMaxFrameSize);
  EXPECT_TRUE(Telemetry::decode(singleFrame(bytes)).ok());
}

TEST(LinkMessages, RoleMessagesCheckTheirFields) {
  Decoded<Message> d = decodeMessage(frameOf(MessageType::kControl, Bytes{2, 0, 0, 0}));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, ErrorCode::kBadPayload);
  EXPECT_EQ(d.error().message,
            "CONTROL payload: field 'action' expected 0 (release) or 1 (take), got 2");
  d = decodeMessage(frameOf(MessageType::kControl, Bytes{0, 0, 0, 0}));
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(std::get<Control>(d.value()).action, ControlAction::kRelease);
  EXPECT_EQ(Control{ControlAction::kTake}.encodePayload(), (Bytes{1, 0, 0, 0}));

  const ControlState answer{7, SessionRole::kObserver, true, 2};
  EXPECT_EQ(answer.encodePayload(), (Bytes{7, 0, 0, 0, 0, 1, 0, 0, 2, 0, 0, 0}));
  Bytes payload = answer.encodePayload();
  payload[4] = 2;
  d = decodeMessage(frameOf(MessageType::kControlState, payload));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message,
            "CONTROL_STATE payload: field 'role' expected 0 (observer) or 1 (controller), got 2");
  payload = answer.encodePayload();
  payload[5] = 3;
  d = decodeMessage(frameOf(MessageType::kControlState, payload));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message, "CONTROL_STATE payload: field 'held' expected 0 or 1, got 3");
  payload[5] = 0;
  d = decodeMessage(frameOf(MessageType::kControlState, payload));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message,
            "CONTROL_STATE payload: field 'holder_session_id' expected 0 when 'held' is 0, got 2");
  EXPECT_THROW((ControlState{1, SessionRole::kController, false, 0}.encode(0)),
               std::invalid_argument);
  EXPECT_THROW((ControlState{1, SessionRole::kObserver, true, 0}.encode(0)), std::invalid_argument);
  EXPECT_NO_THROW((ControlState{kNoRequest, SessionRole::kObserver, false, 0}.encode(0)));
  EXPECT_EQ(messageDirection(MessageType::kControl), Direction::kClientToServer);
  EXPECT_EQ(messageDirection(MessageType::kControlState), Direction::kServerToClient);
  EXPECT_FALSE(allowedDuringHandshake(MessageType::kControl));
  EXPECT_EQ(sessionRoleName(SessionRole::kController), "controller");
  EXPECT_EQ(controlActionName(ControlAction::kRelease), "release");
}

TEST(LinkMessages, MinorOneFieldsOfHelloAndWelcome) {
  Decoded<Message> d =
      decodeMessage(frameOf(MessageType::kHello, R"({"protocol_version":1,"client_name":"c"})"));
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(std::get<Hello>(d.value()).protocolMinor, 0);
  const Bytes legacy = Hello{1, "c", 100, 500}.encodePayload();
  EXPECT_EQ(std::string(legacy.begin(), legacy.end()).find("protocol_minor"), std::string::npos);
  d = decodeMessage(frameOf(MessageType::kHello,
                            R"({"protocol_version":1,"client_name":"c","protocol_minor":70000})"));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().message,
            "HELLO payload: field 'protocol_minor' expected an integer in [0, 65535], got 70000");

  Welcome w = test::sampleWelcome();
  const Bytes bytes = w.encodePayload();
  const std::string text(bytes.begin(), bytes.end());
  EXPECT_NE(text.find(R"("protocol_minor":1)"), std::string::npos);
  EXPECT_NE(text.find(R"("role":"observer")"), std::string::npos);
  EXPECT_NE(text.find(R"("session_id":3)"), std::string::npos);
  EXPECT_NE(text.find(R"("max_sessions":8)"), std::string::npos);

  w.protocolMinor = 0;
  EXPECT_TRUE(w.check().has_value());
  w.sessionId = 0;
  w.maxSessions = 0;
  EXPECT_FALSE(w.check().has_value());
  const Bytes old = w.encodePayload();
  EXPECT_EQ(std::string(old.begin(), old.end()).find("session_id"), std::string::npos);
  Decoded<Welcome> back = Welcome::decodePayload(old);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back.value(), w);

  std::string bad = text;
  bad.replace(bad.find(R"("role":"observer")"), 17, R"("role":"admin")");
  Decoded<Welcome> refused = Welcome::decodePayload(Bytes(bad.begin(), bad.end()));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "WELCOME payload: field 'role' expected observer or controller, got 'admin'");
}

}  // namespace
}  // namespace fivebar::link
