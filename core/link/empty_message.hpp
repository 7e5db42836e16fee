#pragma once
// Messages without payload (GET_PARAMS, ARM, DISARM, START, STOP, RESET_FAULT, GET_STATE,
// UNSUBSCRIBE): one template, one distinct type per message type number. A receiver rejects a
// non-empty payload (BAD_PAYLOAD).

#include <optional>

#include "core/link/byte_io.hpp"
#include "core/link/decoded.hpp"
#include "core/link/frame.hpp"
#include "core/link/message_codec.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link {

template <MessageType Type>
struct EmptyMessage {
  static constexpr MessageType kType = Type;

  std::optional<LinkError> check() const { return std::nullopt; }
  Bytes encodePayload() const { return {}; }
  Bytes encode(std::uint32_t sequence) const { return detail::encodeMessageFrame(*this, sequence); }
  static Decoded<EmptyMessage> decodePayload(ByteView payload) {
    if (auto e = detail::expectSize(kType, payload, 0)) return *e;
    return EmptyMessage{};
  }
  static Decoded<EmptyMessage> decode(const Frame& frame) {
    return detail::decodeMessageFrame<EmptyMessage>(frame);
  }
  bool operator==(const EmptyMessage&) const = default;
};

}  // namespace fivebar::link
