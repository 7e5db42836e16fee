#pragma once
// Byte strings: the octets that hashes, hex text, CRCs and the link's frames work on.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace fivebar {

using Bytes = std::vector<std::uint8_t>;
using ByteView = std::span<const std::uint8_t>;

/// The bytes of a string, viewed as octets (no copy).
inline ByteView asBytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}
/// The octets of a byte view, as a string view (no copy).
inline std::string_view asText(ByteView bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

}  // namespace fivebar
