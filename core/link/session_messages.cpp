#include "core/link/session_messages.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/common/hex.hpp"
#include "core/link/json_object_reader.hpp"
#include "core/link/json_text.hpp"
#include "core/link/message_codec.hpp"

namespace fivebar::link {

namespace {

using detail::badPayload;
using detail::checkText;
using Json = nlohmann::json;

std::optional<LinkError> checkPeriods(MessageType type, std::uint32_t periodMs,
                                      std::uint32_t timeoutMs) {
  if (periodMs < 1 || periodMs > kMaxHeartbeatMs) {
    return badPayload(type, "field 'heartbeat_period_ms' expected 1.." +
                                std::to_string(kMaxHeartbeatMs) + ", got " +
                                std::to_string(periodMs));
  }
  if (timeoutMs < 1 || timeoutMs > kMaxHeartbeatMs) {
    return badPayload(type, "field 'watchdog_timeout_ms' expected 1.." +
                                std::to_string(kMaxHeartbeatMs) + ", got " +
                                std::to_string(timeoutMs));
  }
  return std::nullopt;
}

Bytes jsonBytes(const Json& value) {
  const std::string text = dumpJson(value);
  return Bytes(text.begin(), text.end());
}

}  // namespace

// ---- HELLO ----

std::optional<LinkError> Hello::check() const {
  if (protocolVersion < 1) {
    return badPayload(kType, "field 'protocol_version' expected 1..65535, got 0");
  }
  if (auto e = checkText(kType, "client_name", clientName, 1, kMaxNameBytes)) return e;
  return checkPeriods(kType, heartbeatPeriodMs, watchdogTimeoutMs);
}

Bytes Hello::encodePayload() const {
  detail::throwIfInvalid(check());
  Json j{{"protocol_version", protocolVersion},
         {"client_name", clientName},
         {"heartbeat_period_ms", heartbeatPeriodMs},
         {"watchdog_timeout_ms", watchdogTimeoutMs}};
  if (protocolMinor > 0) {
    j["protocol_minor"] = protocolMinor;
  }
  return jsonBytes(j);
}

Bytes Hello::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<Hello> Hello::decodePayload(ByteView payload) {
  const std::string what = std::string(messageTypeName(kType)) + " payload";
  Decoded<Json> json = parseJsonObject(asText(payload), what);
  if (!json) return json.error();
  JsonObjectReader r(json.value(), what);
  Hello m;
  std::uint64_t version = 0;
  std::uint64_t minor = 0;
  std::uint64_t period = kDefaultHeartbeatPeriodMs;
  std::uint64_t timeout = kDefaultWatchdogTimeoutMs;
  r.integer("protocol_version", version, 1, 0xFFFF);
  r.integer("protocol_minor", minor, 0, 0xFFFF, true);
  r.text("client_name", m.clientName, 1, kMaxNameBytes);
  r.integer("heartbeat_period_ms", period, 1, kMaxHeartbeatMs, true);
  r.integer("watchdog_timeout_ms", timeout, 1, kMaxHeartbeatMs, true);
  if (!r.ok()) return *r.error();
  m.protocolVersion = static_cast<std::uint16_t>(version);
  m.protocolMinor = static_cast<std::uint16_t>(minor);
  m.heartbeatPeriodMs = static_cast<std::uint32_t>(period);
  m.watchdogTimeoutMs = static_cast<std::uint32_t>(timeout);
  return detail::checked(std::move(m));
}

Decoded<Hello> Hello::decode(const Frame& frame) {
  return detail::decodeMessageFrame<Hello>(frame);
}

// ---- AUTH_CHALLENGE ----

std::optional<LinkError> AuthChallenge::check() const {
  if (algorithm != AuthAlgorithm::kHmacSha256) {
    return badPayload(kType, "field 'algorithm' expected 1 (HMAC-SHA256), got " +
                                 std::to_string(static_cast<unsigned>(algorithm)));
  }
  return std::nullopt;
}

Bytes AuthChallenge::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u8(static_cast<std::uint8_t>(algorithm));
  w.u8(0);
  w.u16(0);
  w.bytes(serverNonce);
  return out;
}

Bytes AuthChallenge::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<AuthChallenge> AuthChallenge::decodePayload(ByteView payload) {
  if (auto e = detail::expectSize(kType, payload, 4 + kNonceSize)) return *e;
  AuthChallenge m;
  m.algorithm = static_cast<AuthAlgorithm>(payload[0]);
  std::copy_n(payload.begin() + 4, kNonceSize, m.serverNonce.begin());
  return detail::checked(std::move(m));
}

Decoded<AuthChallenge> AuthChallenge::decode(const Frame& frame) {
  return detail::decodeMessageFrame<AuthChallenge>(frame);
}

// ---- AUTH_RESPONSE ----

std::optional<LinkError> AuthResponse::check() const {
  return std::nullopt;
}

Bytes AuthResponse::encodePayload() const {
  Bytes out;
  ByteWriter w(out);
  w.bytes(clientNonce);
  w.bytes(mac);
  return out;
}

Bytes AuthResponse::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<AuthResponse> AuthResponse::decodePayload(ByteView payload) {
  if (auto e = detail::expectSize(kType, payload, kNonceSize + kMacSize)) return *e;
  AuthResponse m;
  std::copy_n(payload.begin(), kNonceSize, m.clientNonce.begin());
  std::copy_n(payload.begin() + kNonceSize, kMacSize, m.mac.begin());
  return m;
}

Decoded<AuthResponse> AuthResponse::decode(const Frame& frame) {
  return detail::decodeMessageFrame<AuthResponse>(frame);
}

// ---- WELCOME ----

std::optional<LinkError> Welcome::check() const {
  if (protocolVersion < 1) {
    return badPayload(kType, "field 'protocol_version' expected 1..65535, got 0");
  }
  if (auto e = checkText(kType, "server_name", serverName, 1, kMaxNameBytes)) return e;
  if (auto e = checkText(kType, "robot.id", robot.id, 1, kMaxNameBytes)) return e;
  if (auto e = checkText(kType, "robot.model", robot.model, 0, kMaxNameBytes)) return e;
  if (auto e = checkText(kType, "robot.plant", robot.plant, 0, 64)) return e;
  if (units.size() > 64) {
    return badPayload(
        kType, "field 'units' expected at most 64 members, got " + std::to_string(units.size()));
  }
  for (const auto& [quantity, unit] : units) {
    if (auto e = checkText(kType, "units (key)", quantity, 1, 64)) return e;
    if (auto e = checkText(kType, "units (value)", unit, 0, 64)) return e;
  }
  if (capabilities.size() > 64) {
    return badPayload(kType, "field 'capabilities' expected at most 64 items, got " +
                                 std::to_string(capabilities.size()));
  }
  for (const auto& capability : capabilities) {
    if (auto e = checkText(kType, "capabilities", capability, 1, 64)) return e;
  }
  if (!std::isfinite(sampleTime) || sampleTime <= 0.0) {
    return badPayload(kType, "field 'sample_time_s' expected a positive number, got " +
                                 dumpJson(Json(sampleTime)));
  }
  if (traceColumns.empty() || traceColumns.size() > kMaxTraceColumns) {
    return badPayload(kType, "field 'trace_columns' expected 1.." +
                                 std::to_string(kMaxTraceColumns) + " names, got " +
                                 std::to_string(traceColumns.size()));
  }
  std::set<std::string_view> seen;
  for (const auto& column : traceColumns) {
    if (auto e = checkText(kType, "trace_columns", column, 1, 64)) return e;
    if (!seen.insert(column).second) {
      return badPayload(kType,
                        "field 'trace_columns' expected unique names, got '" + column + "' twice");
    }
  }
  if (traceUnits.size() != traceColumns.size()) {
    return badPayload(kType, "field 'trace_units' expected " + std::to_string(traceColumns.size()) +
                                 " units (one per trace column), got " +
                                 std::to_string(traceUnits.size()));
  }
  for (const auto& unit : traceUnits) {
    if (auto e = checkText(kType, "trace_units", unit, 0, 32)) return e;
  }
  if (auto e = checkPeriods(kType, heartbeatPeriodMs, watchdogTimeoutMs)) return e;
  if (watchdogTimeoutMs <= heartbeatPeriodMs) {
    return badPayload(kType,
                      "field 'watchdog_timeout_ms' expected more than the heartbeat "
                      "period " +
                          std::to_string(heartbeatPeriodMs) + ", got " +
                          std::to_string(watchdogTimeoutMs));
  }
  if (maxFrameSize < kMinAnnouncedFrameSize || maxFrameSize > kMaxFrameSize) {
    return badPayload(
        kType, "field 'max_frame_size' expected " + std::to_string(kMinAnnouncedFrameSize) + ".." +
                   std::to_string(kMaxFrameSize) + ", got " + std::to_string(maxFrameSize));
  }
  if (!toControllerState(static_cast<std::uint8_t>(state))) {
    return badPayload(kType, "field 'state' expected a controller state, got number " +
                                 std::to_string(static_cast<unsigned>(state)));
  }
  if (protocolMinor == 0 &&
      (sessionId != 0 || maxSessions != 0 || role != SessionRole::kObserver)) {
    return badPayload(kType,
                      "fields 'session_id', 'role' and 'max_sessions' expected only with "
                      "'protocol_minor' >= 1, got protocol_minor 0");
  }
  if (protocolMinor > 0) {
    if (sessionId == 0) {
      return badPayload(kType, "field 'session_id' expected 1..4294967295, got 0");
    }
    if (maxSessions == 0) {
      return badPayload(kType, "field 'max_sessions' expected 1..4294967295, got 0");
    }
    if (static_cast<unsigned>(role) > 1) {
      return badPayload(kType, "field 'role' expected observer or controller, got number " +
                                   std::to_string(static_cast<unsigned>(role)));
    }
  }
  return detail::checkHash(kType, "params_hash", paramsHash);
}

Bytes Welcome::encodePayload() const {
  detail::throwIfInvalid(check());
  Json j{{"protocol_version", protocolVersion},
         {"server_name", serverName},
         {"robot", {{"id", robot.id}, {"model", robot.model}, {"plant", robot.plant}}},
         {"units", units},
         {"capabilities", capabilities},
         {"sample_time_s", sampleTime},
         {"trace_columns", traceColumns},
         {"trace_units", traceUnits},
         {"heartbeat_period_ms", heartbeatPeriodMs},
         {"watchdog_timeout_ms", watchdogTimeoutMs},
         {"max_frame_size", maxFrameSize},
         {"state", std::string(controllerStateName(state))},
         {"params_hash", paramsHash}};
  if (serverProof) {
    j["server_proof"] = toHex(*serverProof);
  }
  if (protocolMinor > 0) {
    j["protocol_minor"] = protocolMinor;
    j["session_id"] = sessionId;
    j["role"] = std::string(sessionRoleName(role));
    j["max_sessions"] = maxSessions;
  }
  return jsonBytes(j);
}

Bytes Welcome::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<Welcome> Welcome::decodePayload(ByteView payload) {
  const std::string what = std::string(messageTypeName(kType)) + " payload";
  Decoded<Json> json = parseJsonObject(asText(payload), what);
  if (!json) return json.error();
  JsonObjectReader r(json.value(), what);
  Welcome m;
  std::uint64_t version = 0;
  std::uint64_t period = 0;
  std::uint64_t timeout = 0;
  std::uint64_t frameSize = 0;
  std::string state;
  std::string proof;
  r.integer("protocol_version", version, 1, 0xFFFF);
  r.text("server_name", m.serverName, 1, kMaxNameBytes);
  if (const Json* robot = r.object("robot")) {
    JsonObjectReader rr(*robot, what + ", object 'robot'");
    rr.text("id", m.robot.id, 1, kMaxNameBytes);
    rr.text("model", m.robot.model, 0, kMaxNameBytes);
    rr.text("plant", m.robot.plant, 0, 64);
    if (!rr.ok()) return *rr.error();
  }
  r.textMap("units", m.units, 64, 64);
  r.textArray("capabilities", m.capabilities, 64, 1, 64);
  r.positiveNumber("sample_time_s", m.sampleTime);
  r.textArray("trace_columns", m.traceColumns, kMaxTraceColumns, 1, 64);
  r.textArray("trace_units", m.traceUnits, kMaxTraceColumns, 0, 32);
  r.integer("heartbeat_period_ms", period, 1, kMaxHeartbeatMs);
  r.integer("watchdog_timeout_ms", timeout, 1, kMaxHeartbeatMs);
  r.integer("max_frame_size", frameSize, kMinAnnouncedFrameSize, kMaxFrameSize);
  r.text("state", state, 1, 16);
  r.text("params_hash", m.paramsHash, 64, 64);
  r.text("server_proof", proof, 64, 64, true);
  std::uint64_t minor = 0;
  std::uint64_t sessionId = 0;
  std::uint64_t maxSessions = 0;
  std::string role = "observer";
  r.integer("protocol_minor", minor, 0, 0xFFFF, true);
  if (minor > 0) {
    r.integer("session_id", sessionId, 1, 0xFFFFFFFFu);
    r.text("role", role, 1, 16);
    r.integer("max_sessions", maxSessions, 1, 0xFFFFFFFFu);
  }
  if (!r.ok()) return *r.error();
  if (role == "controller") {
    m.role = SessionRole::kController;
  } else if (role != "observer") {
    return badPayload(kType, "field 'role' expected observer or controller, got '" + role + "'");
  }
  m.protocolMinor = static_cast<std::uint16_t>(minor);
  m.sessionId = static_cast<std::uint32_t>(sessionId);
  m.maxSessions = static_cast<std::uint32_t>(maxSessions);
  const auto parsedState = controllerStateFromName(state);
  if (!parsedState) {
    return badPayload(kType,
                      "field 'state' expected idle, armed, running, safe_hold or fault, "
                      "got '" +
                          state + "'");
  }
  if (json.value().contains("server_proof")) {
    const auto bytes = fromHex(proof);
    if (!bytes || !isLowerHex(proof, 2 * kMacSize)) {
      return badPayload(
          kType, "field 'server_proof' expected 64 lowercase hex digits, got '" + proof + "'");
    }
    Mac mac{};
    std::copy(bytes->begin(), bytes->end(), mac.begin());
    m.serverProof = mac;
  }
  m.protocolVersion = static_cast<std::uint16_t>(version);
  m.heartbeatPeriodMs = static_cast<std::uint32_t>(period);
  m.watchdogTimeoutMs = static_cast<std::uint32_t>(timeout);
  m.maxFrameSize = static_cast<std::uint32_t>(frameSize);
  m.state = *parsedState;
  return detail::checked(std::move(m));
}

Decoded<Welcome> Welcome::decode(const Frame& frame) {
  return detail::decodeMessageFrame<Welcome>(frame);
}

// ---- HEARTBEAT ----

std::optional<LinkError> Heartbeat::check() const {
  return std::nullopt;
}

Bytes Heartbeat::encodePayload() const {
  Bytes out;
  ByteWriter w(out);
  w.u64(sentNs);
  w.u64(echoNs);
  return out;
}

Bytes Heartbeat::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<Heartbeat> Heartbeat::decodePayload(ByteView payload) {
  if (auto e = detail::expectSize(kType, payload, 16)) return *e;
  ByteReader r(payload);
  Heartbeat m;
  r.u64(m.sentNs);
  r.u64(m.echoNs);
  return m;
}

Decoded<Heartbeat> Heartbeat::decode(const Frame& frame) {
  return detail::decodeMessageFrame<Heartbeat>(frame);
}

// ---- BYE ----

std::optional<LinkError> Bye::check() const {
  return checkText(kType, "text", text, 0, kMaxByeTextBytes);
}

Bytes Bye::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u16(static_cast<std::uint16_t>(reason));
  w.u16(0);
  w.text(text);
  return out;
}

Bytes Bye::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<Bye> Bye::decodePayload(ByteView payload) {
  if (auto e = detail::expectSizeIn(kType, payload, 4, 4 + kMaxByeTextBytes)) return *e;
  ByteReader r(payload);
  std::uint16_t reason = 0;
  std::uint16_t reserved = 0;
  r.u16(reason);
  r.u16(reserved);
  Bye m;
  m.reason = static_cast<ByeReason>(reason);
  m.text = std::string(asText(r.rest()));
  return detail::checked(std::move(m));
}

Decoded<Bye> Bye::decode(const Frame& frame) {
  return detail::decodeMessageFrame<Bye>(frame);
}

// ---- ERROR ----

std::optional<LinkError> ErrorMessage::check() const {
  return checkText(kType, "text", text, 0, kMaxErrorTextBytes);
}

Bytes ErrorMessage::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u16(static_cast<std::uint16_t>(code));
  w.u8(fatal ? 1 : 0);
  w.u8(0);
  w.u32(requestSeq);
  w.text(text);
  return out;
}

Bytes ErrorMessage::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<ErrorMessage> ErrorMessage::decodePayload(ByteView payload) {
  if (auto e = detail::expectSizeIn(kType, payload, 8, 8 + kMaxErrorTextBytes)) return *e;
  ByteReader r(payload);
  std::uint16_t code = 0;
  std::uint8_t fatal = 0;
  std::uint8_t reserved = 0;
  ErrorMessage m;
  r.u16(code);
  r.u8(fatal);
  r.u8(reserved);
  r.u32(m.requestSeq);
  if (fatal > 1) {
    return badPayload(kType, "field 'fatal' expected 0 or 1, got " + std::to_string(fatal));
  }
  m.code = static_cast<ErrorCode>(code);
  m.fatal = fatal == 1;
  m.text = std::string(asText(r.rest()));
  return detail::checked(std::move(m));
}

Decoded<ErrorMessage> ErrorMessage::decode(const Frame& frame) {
  return detail::decodeMessageFrame<ErrorMessage>(frame);
}

}  // namespace fivebar::link
