#pragma once
// Shared steps of the message encoders and decoders (used by the *_messages.cpp files):
// type checks, size checks, and the encode-after-check rule (encoders throw
// std::invalid_argument for a message its decoder would reject).

#include <stdexcept>
#include <string>

#include "core/link/byte_io.hpp"
#include "core/link/decoded.hpp"
#include "core/link/frame.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link::detail {

std::string typeLabel(MessageType type);
LinkError badPayload(MessageType type, const std::string& problem);
/// BAD_PAYLOAD unless payload.size() == size.
std::optional<LinkError> expectSize(MessageType type, ByteView payload, std::size_t size);
/// BAD_PAYLOAD unless minSize <= payload.size() <= maxSize.
std::optional<LinkError> expectSizeIn(MessageType type, ByteView payload, std::size_t minSize,
                                      std::size_t maxSize);
/// UNEXPECTED_MESSAGE unless the frame carries `type`.
std::optional<LinkError> expectType(MessageType type, const Frame& frame);
/// BAD_PAYLOAD unless `text` is well-formed UTF-8 of at most maxBytes bytes.
std::optional<LinkError> checkText(MessageType type, const char* field, std::string_view text,
                                   std::size_t minBytes, std::size_t maxBytes);
/// BAD_PAYLOAD unless `hash` is 64 lowercase hex digits.
std::optional<LinkError> checkHash(MessageType type, const char* field, std::string_view hash);

/// Throws std::invalid_argument with the message of `error`, if any.
void throwIfInvalid(const std::optional<LinkError>& error);

/// The frame of a message (check(), then encodePayload()).
template <typename M>
Bytes encodeMessageFrame(const M& message, std::uint32_t sequence) {
  return encodeFrame(M::kType, sequence, message.encodePayload());
}

/// Type check, then the payload decoder.
template <typename M>
Decoded<M> decodeMessageFrame(const Frame& frame) {
  if (auto error = expectType(M::kType, frame)) {
    return *error;
  }
  return M::decodePayload(frame.payload);
}

/// Decoded value if check() accepts it, else check()'s error.
template <typename M>
Decoded<M> checked(M message) {
  if (auto error = message.check()) {
    return *error;
  }
  return message;
}

}  // namespace fivebar::link::detail
