#include "core/link/role_messages.hpp"

#include <string>

#include "core/link/message_codec.hpp"

namespace fivebar::link {

std::string_view controlActionName(ControlAction action) {
  switch (action) {
    case ControlAction::kRelease:
      return "release";
    case ControlAction::kTake:
      return "take";
  }
  return "unknown";
}

std::string_view sessionRoleName(SessionRole role) {
  switch (role) {
    case SessionRole::kObserver:
      return "observer";
    case SessionRole::kController:
      return "controller";
  }
  return "unknown";
}

std::optional<LinkError> Control::check() const {
  const auto raw = static_cast<unsigned>(action);
  if (raw > 1) {
    return detail::badPayload(
        kType, "field 'action' expected 0 (release) or 1 (take), got " + std::to_string(raw));
  }
  return std::nullopt;
}

Bytes Control::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u8(static_cast<std::uint8_t>(action));
  w.u8(0);
  w.u16(0);
  return out;
}

Bytes Control::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<Control> Control::decodePayload(ByteView payload) {
  if (auto e = detail::expectSize(kType, payload, 4)) return *e;
  ByteReader r(payload);
  std::uint8_t action = 0;
  r.u8(action);
  Control m;
  m.action = static_cast<ControlAction>(action);
  return detail::checked(std::move(m));
}

Decoded<Control> Control::decode(const Frame& frame) {
  return detail::decodeMessageFrame<Control>(frame);
}

std::optional<LinkError> ControlState::check() const {
  const auto rawRole = static_cast<unsigned>(role);
  if (rawRole > 1) {
    return detail::badPayload(kType, "field 'role' expected 0 (observer) or 1 (controller), got " +
                                         std::to_string(rawRole));
  }
  if (!held && holderSessionId != 0) {
    return detail::badPayload(kType, "field 'holder_session_id' expected 0 when 'held' is 0, got " +
                                         std::to_string(holderSessionId));
  }
  if (held && holderSessionId == 0) {
    return detail::badPayload(
        kType, "field 'holder_session_id' expected a session id >= 1 when 'held' is 1, got 0");
  }
  if (role == SessionRole::kController && !held) {
    return detail::badPayload(kType, "field 'held' expected 1 when 'role' is controller, got 0");
  }
  return std::nullopt;
}

Bytes ControlState::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u32(requestSeq);
  w.u8(static_cast<std::uint8_t>(role));
  w.u8(held ? 1 : 0);
  w.u16(0);
  w.u32(holderSessionId);
  return out;
}

Bytes ControlState::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<ControlState> ControlState::decodePayload(ByteView payload) {
  if (auto e = detail::expectSize(kType, payload, 12)) return *e;
  ByteReader r(payload);
  ControlState m;
  std::uint8_t role = 0;
  std::uint8_t held = 0;
  std::uint16_t reserved = 0;
  r.u32(m.requestSeq);
  r.u8(role);
  r.u8(held);
  r.u16(reserved);
  r.u32(m.holderSessionId);
  if (held > 1) {
    return detail::badPayload(kType, "field 'held' expected 0 or 1, got " + std::to_string(held));
  }
  m.role = static_cast<SessionRole>(role);
  m.held = held == 1;
  return detail::checked(std::move(m));
}

Decoded<ControlState> ControlState::decode(const Frame& frame) {
  return detail::decodeMessageFrame<ControlState>(frame);
}

}  // namespace fivebar::link
