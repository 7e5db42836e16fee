#pragma once
// HMAC-SHA256 (RFC 2104 with SHA-256, test vectors in RFC 4231) through OpenSSL's libcrypto,
// and a constant-time comparison for MACs.

#include "core/common/sha256.hpp"
#include "core/link/byte_io.hpp"

namespace fivebar::link {

Sha256Digest hmacSha256(ByteView key, ByteView message);
/// Equal sizes and equal bytes, in time independent of where they differ.
bool constantTimeEqual(ByteView a, ByteView b);

}  // namespace fivebar::link
