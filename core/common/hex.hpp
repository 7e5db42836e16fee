#pragma once
// Lowercase hexadecimal text of byte strings (hashes, MACs and nonces in JSON and logs).

#include <optional>
#include <string>
#include <string_view>

#include "core/common/bytes.hpp"

namespace fivebar {

/// Two lowercase hex digits per byte.
std::string toHex(ByteView bytes);
/// The bytes of an even-length hex string (either case); nullopt for any other character or an
/// odd length.
std::optional<Bytes> fromHex(std::string_view hex);
/// True for exactly `digits` lowercase hex digits (the form of every hash on the wire).
bool isLowerHex(std::string_view text, std::size_t digits);

}  // namespace fivebar
