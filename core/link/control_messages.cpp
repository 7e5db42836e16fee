#include "core/link/control_messages.hpp"

#include "core/link/message_codec.hpp"

namespace fivebar::link {

std::optional<LinkError> State::check() const {
  const char* field = nullptr;
  unsigned value = 0;
  if (!toControllerState(static_cast<std::uint8_t>(state))) {
    field = "state";
    value = static_cast<unsigned>(state);
  } else if (!toControllerState(static_cast<std::uint8_t>(previous))) {
    field = "previous";
    value = static_cast<unsigned>(previous);
  }
  if (field != nullptr) {
    return detail::badPayload(kType, std::string("field '") + field +
                                         "' expected a controller state 0..4, got " +
                                         std::to_string(value));
  }
  if (!toStateReason(static_cast<std::uint8_t>(reason))) {
    return detail::badPayload(kType, "field 'reason' expected a state reason 0..7, got " +
                                         std::to_string(static_cast<unsigned>(reason)));
  }
  return std::nullopt;
}

Bytes State::encodePayload() const {
  detail::throwIfInvalid(check());
  Bytes out;
  ByteWriter w(out);
  w.u32(requestSeq);
  w.u8(static_cast<std::uint8_t>(state));
  w.u8(static_cast<std::uint8_t>(previous));
  w.u8(static_cast<std::uint8_t>(reason));
  w.u8(0);
  w.u64(cycle);
  return out;
}

Bytes State::encode(std::uint32_t sequence) const {
  return detail::encodeMessageFrame(*this, sequence);
}

Decoded<State> State::decodePayload(ByteView payload) {
  if (auto e = detail::expectSize(kType, payload, 16)) return *e;
  ByteReader r(payload);
  State m;
  std::uint8_t state = 0;
  std::uint8_t previous = 0;
  std::uint8_t reason = 0;
  std::uint8_t reserved = 0;
  r.u32(m.requestSeq);
  r.u8(state);
  r.u8(previous);
  r.u8(reason);
  r.u8(reserved);
  r.u64(m.cycle);
  m.state = static_cast<ControllerState>(state);
  m.previous = static_cast<ControllerState>(previous);
  m.reason = static_cast<StateReason>(reason);
  return detail::checked(std::move(m));
}

Decoded<State> State::decode(const Frame& frame) {
  return detail::decodeMessageFrame<State>(frame);
}

}  // namespace fivebar::link
