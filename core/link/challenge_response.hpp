#pragma once
// Challenge-response authentication of a link session with a shared secret (HMAC-SHA256 over
// both nonces and the client name; the secret never travels). Both directions are proven:
//   client_mac   = HMAC(secret, "FIVEBAR-LINK-1 CLIENT" 0x00 server_nonce client_nonce name)
//   server_proof = HMAC(secret, "FIVEBAR-LINK-1 SERVER" 0x00 server_nonce client_nonce name)

#include <string_view>

#include "core/link/byte_io.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link {

/// A shared secret shorter than this is refused by both ends.
inline constexpr std::size_t kMinSecretSize = 16;

/// 32 bytes from OpenSSL's CSPRNG. Throws std::runtime_error if it cannot deliver.
Nonce randomNonce();
/// What the client sends in AUTH_RESPONSE.
Mac clientMac(ByteView secret, const Nonce& serverNonce, const Nonce& clientNonce,
              std::string_view clientName);
/// What the server sends in WELCOME.server_proof.
Mac serverProof(ByteView secret, const Nonce& serverNonce, const Nonce& clientNonce,
                std::string_view clientName);
/// Constant-time comparison of two MACs.
bool macEqual(const Mac& a, const Mac& b);

}  // namespace fivebar::link
