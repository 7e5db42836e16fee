#include "core/link/message_codec.hpp"

#include "core/common/hex.hpp"
#include "core/common/utf8.hpp"

namespace fivebar::link::detail {

std::string typeLabel(MessageType type) {
  const auto raw = static_cast<std::uint8_t>(type);
  return std::string(messageTypeName(type)) + " (type 0x" + toHex(ByteView(&raw, 1)) + ")";
}

LinkError badPayload(MessageType type, const std::string& problem) {
  return LinkError{ErrorCode::kBadPayload,
                   std::string(messageTypeName(type)) + " payload: " + problem};
}

std::optional<LinkError> expectSize(MessageType type, ByteView payload, std::size_t size) {
  if (payload.size() != size) {
    return badPayload(
        type, "expected " + std::to_string(size) + " bytes, got " + std::to_string(payload.size()));
  }
  return std::nullopt;
}

std::optional<LinkError> expectSizeIn(MessageType type, ByteView payload, std::size_t minSize,
                                      std::size_t maxSize) {
  if (payload.size() < minSize || payload.size() > maxSize) {
    return badPayload(type, "expected " + std::to_string(minSize) + ".." + std::to_string(maxSize) +
                                " bytes, got " + std::to_string(payload.size()));
  }
  return std::nullopt;
}

std::optional<LinkError> expectType(MessageType type, const Frame& frame) {
  if (frame.type != static_cast<std::uint8_t>(type)) {
    const auto got = frame.messageType();
    const std::string gotLabel =
        got ? typeLabel(*got) : "type 0x" + toHex(ByteView(&frame.type, 1));
    return LinkError{ErrorCode::kUnexpectedMessage,
                     "expected a " + typeLabel(type) + " frame, got " + gotLabel};
  }
  return std::nullopt;
}

std::optional<LinkError> checkText(MessageType type, const char* field, std::string_view text,
                                   std::size_t minBytes, std::size_t maxBytes) {
  if (text.size() < minBytes || text.size() > maxBytes) {
    return badPayload(type, std::string("field '") + field + "' expected " +
                                std::to_string(minBytes) + ".." + std::to_string(maxBytes) +
                                " bytes, got " + std::to_string(text.size()));
  }
  if (!isValidUtf8(text)) {
    return badPayload(
        type, std::string("field '") + field + "' expected well-formed UTF-8, got malformed bytes");
  }
  return std::nullopt;
}

std::optional<LinkError> checkHash(MessageType type, const char* field, std::string_view hash) {
  if (!isLowerHex(hash, 64)) {
    const std::string shown(hash.substr(0, 70));
    return badPayload(type, std::string("field '") + field +
                                "' expected 64 lowercase hex digits (SHA-256), got " +
                                std::to_string(hash.size()) + " bytes" +
                                (isValidUtf8(shown) ? " '" + shown + "'" : std::string()));
  }
  return std::nullopt;
}

void throwIfInvalid(const std::optional<LinkError>& error) {
  if (error) {
    throw std::invalid_argument(error->message);
  }
}

}  // namespace fivebar::link::detail
