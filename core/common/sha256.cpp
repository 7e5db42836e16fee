#include "core/common/sha256.hpp"

#include <openssl/evp.h>

#include <stdexcept>

#include "core/common/hex.hpp"

namespace fivebar {

Sha256Digest sha256(ByteView data) {
  Sha256Digest digest{};
  unsigned int size = 0;
  if (EVP_Digest(data.data(), data.size(), digest.data(), &size, EVP_sha256(), nullptr) != 1 ||
      size != digest.size()) {
    throw std::runtime_error("sha256: OpenSSL EVP_Digest failed (expected a 32-byte digest)");
  }
  return digest;
}

std::string sha256Hex(std::string_view text) {
  return toHex(sha256(asBytes(text)));
}

}  // namespace fivebar
