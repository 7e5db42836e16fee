#include "core/link/hmac_sha256.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <stdexcept>

namespace fivebar::link {

Sha256Digest hmacSha256(ByteView key, ByteView message) {
  Sha256Digest mac{};
  std::size_t size = 0;
  // OpenSSL refuses a null key pointer even with length 0: give it a valid one.
  static const std::uint8_t kEmpty = 0;
  const std::uint8_t* keyData = key.empty() ? &kEmpty : key.data();
  const std::uint8_t* messageData = message.empty() ? &kEmpty : message.data();
  if (EVP_Q_mac(nullptr, "HMAC", nullptr, "SHA256", nullptr, keyData, key.size(), messageData,
                message.size(), mac.data(), mac.size(), &size) == nullptr ||
      size != mac.size()) {
    throw std::runtime_error("hmacSha256: OpenSSL EVP_Q_mac failed (expected a 32-byte MAC)");
  }
  return mac;
}

bool constantTimeEqual(ByteView a, ByteView b) {
  if (a.size() != b.size()) {
    return false;
  }
  return a.empty() || CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

}  // namespace fivebar::link
