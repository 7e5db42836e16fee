#include "core/link/challenge_response.hpp"

#include <openssl/rand.h>

#include <stdexcept>

#include "core/link/hmac_sha256.hpp"

namespace fivebar::link {

namespace {

Mac authMac(std::string_view label, ByteView secret, const Nonce& serverNonce,
            const Nonce& clientNonce, std::string_view clientName) {
  Bytes message;
  ByteWriter w(message);
  w.text(label);
  w.u8(0);
  w.bytes(serverNonce);
  w.bytes(clientNonce);
  w.text(clientName);
  return hmacSha256(secret, message);
}

}  // namespace

Nonce randomNonce() {
  Nonce nonce{};
  if (RAND_bytes(nonce.data(), static_cast<int>(nonce.size())) != 1) {
    throw std::runtime_error("randomNonce: OpenSSL RAND_bytes failed (expected 32 random bytes)");
  }
  return nonce;
}

Mac clientMac(ByteView secret, const Nonce& serverNonce, const Nonce& clientNonce,
              std::string_view clientName) {
  return authMac("FIVEBAR-LINK-1 CLIENT", secret, serverNonce, clientNonce, clientName);
}

Mac serverProof(ByteView secret, const Nonce& serverNonce, const Nonce& clientNonce,
                std::string_view clientName) {
  return authMac("FIVEBAR-LINK-1 SERVER", secret, serverNonce, clientNonce, clientName);
}

bool macEqual(const Mac& a, const Mac& b) {
  return constantTimeEqual(a, b);
}

}  // namespace fivebar::link
