#pragma once
// SHA-256 (FIPS 180-4) through OpenSSL's libcrypto. The hash of a parameter set on the link is
// sha256Hex of its canonical JSON text (see canonical_json.hpp).

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/common/bytes.hpp"

namespace fivebar {

using Sha256Digest = std::array<std::uint8_t, 32>;

Sha256Digest sha256(ByteView data);
/// 64 lowercase hex digits of the SHA-256 of the bytes of `text`.
std::string sha256Hex(std::string_view text);

}  // namespace fivebar
