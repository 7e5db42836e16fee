#include <gtest/gtest.h>

#include <string>

#include "core/common/crc32.hpp"
#include "core/common/hex.hpp"
#include "core/common/sha256.hpp"
#include "core/link/challenge_response.hpp"
#include "core/link/hmac_sha256.hpp"

namespace fivebar::link {
namespace {

Bytes repeat(std::uint8_t byte, std::size_t n) {
  return Bytes(n, byte);
}

std::string hmacHex(ByteView key, std::string_view data) {
  return toHex(hmacSha256(key, asBytes(data)));
}

TEST(LinkCrc32, CheckValueOfTheIeeeCrc) {
  EXPECT_EQ(crc32(asBytes("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32(asBytes("")), 0u);
}

TEST(LinkCrc32, ContinuesAcrossPieces) {
  const std::string text = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(crc32(asBytes(text)), 0x414FA339u);
  for (std::size_t k = 0; k <= text.size(); ++k) {
    const std::uint32_t first = crc32(asBytes(std::string_view(text).substr(0, k)));
    EXPECT_EQ(crc32(asBytes(std::string_view(text).substr(k)), first), 0x414FA339u) << k;
  }
}

TEST(LinkSha256, KnownVectors) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// RFC 4231, section 4: test cases 1..7, HMAC-SHA-256.
TEST(LinkHmacSha256, Rfc4231TestCase1) {
  EXPECT_EQ(hmacHex(repeat(0x0b, 20), "Hi There"),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
}

TEST(LinkHmacSha256, Rfc4231TestCase2KeyShorterThanOutput) {
  EXPECT_EQ(hmacHex(asBytes("Jefe"), "what do ya want for nothing?"),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
}

TEST(LinkHmacSha256, Rfc4231TestCase3) {
  const Bytes data = repeat(0xdd, 50);
  EXPECT_EQ(toHex(hmacSha256(repeat(0xaa, 20), data)),
            "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe");
}

TEST(LinkHmacSha256, Rfc4231TestCase4) {
  Bytes key;
  for (std::uint8_t b = 1; b <= 25; ++b) key.push_back(b);
  EXPECT_EQ(toHex(hmacSha256(key, repeat(0xcd, 50))),
            "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b");
}

TEST(LinkHmacSha256, Rfc4231TestCase5TruncatedTo128Bits) {
  EXPECT_EQ(hmacHex(repeat(0x0c, 20), "Test With Truncation").substr(0, 32),
            "a3b6167473100ee06e0c796c2955552b");
}

TEST(LinkHmacSha256, Rfc4231TestCase6KeyLargerThanBlock) {
  EXPECT_EQ(hmacHex(repeat(0xaa, 131), "Test Using Larger Than Block-Size Key - Hash Key First"),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
}

TEST(LinkHmacSha256, Rfc4231TestCase7KeyAndDataLargerThanBlock) {
  EXPECT_EQ(hmacHex(repeat(0xaa, 131),
                    "This is a test using a larger than block-size key and a larger than "
                    "block-size data. The key needs to be hashed before being used by the HMAC "
                    "algorithm."),
            "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
}

TEST(LinkHmacSha256, EmptyKeyAndMessage) {
  // Python: hmac.new(b"", b"", hashlib.sha256).hexdigest()
  EXPECT_EQ(toHex(hmacSha256({}, {})),
            "b613679a0814d9ec772f95d778c35fc5ff1697c493715653c6c712144292c5ad");
}

TEST(LinkHmacSha256, ConstantTimeEqual) {
  const Bytes a{1, 2, 3};
  const Bytes b{1, 2, 4};
  EXPECT_TRUE(constantTimeEqual(a, a));
  EXPECT_FALSE(constantTimeEqual(a, b));
  EXPECT_FALSE(constantTimeEqual(a, Bytes{1, 2}));
  EXPECT_TRUE(constantTimeEqual({}, {}));
}

TEST(LinkChallengeResponse, BothSidesAgreeAndDirectionsDiffer) {
  const std::string secretText = "0123456789abcdef-shared-secret";
  const ByteView secret = asBytes(secretText);
  const Nonce serverNonce = randomNonce();
  const Nonce clientNonce = randomNonce();
  EXPECT_NE(serverNonce, clientNonce);
  const Mac client = clientMac(secret, serverNonce, clientNonce, "studio");
  EXPECT_TRUE(macEqual(client, clientMac(secret, serverNonce, clientNonce, "studio")));
  EXPECT_FALSE(macEqual(client, serverProof(secret, serverNonce, clientNonce, "studio")));
  EXPECT_FALSE(macEqual(client, clientMac(secret, clientNonce, serverNonce, "studio")));
  EXPECT_FALSE(macEqual(client, clientMac(secret, serverNonce, clientNonce, "studio2")));
  EXPECT_FALSE(macEqual(
      client, clientMac(asBytes("another-secret-of-16+"), serverNonce, clientNonce, "studio")));
}

TEST(LinkChallengeResponse, MacIsHmacOverTheSpecifiedMessage) {
  Nonce serverNonce{};
  Nonce clientNonce{};
  serverNonce.fill(0x11);
  clientNonce.fill(0x22);
  const std::string secret = "fivebar-test-secret";
  std::string message = std::string("FIVEBAR-LINK-1 CLIENT") + '\0';
  message.append(32, '\x11');
  message.append(32, '\x22');
  message += "studio";
  EXPECT_EQ(clientMac(asBytes(secret), serverNonce, clientNonce, "studio"),
            hmacSha256(asBytes(secret), asBytes(message)));
}

TEST(LinkHex, RoundTripAndRejects) {
  const Bytes bytes{0x00, 0x7f, 0x80, 0xff};
  EXPECT_EQ(toHex(bytes), "007f80ff");
  EXPECT_EQ(fromHex("007F80ff"), bytes);
  EXPECT_FALSE(fromHex("abc").has_value());
  EXPECT_FALSE(fromHex("zz").has_value());
  EXPECT_TRUE(isLowerHex("00ff", 4));
  EXPECT_FALSE(isLowerHex("00FF", 4));
  EXPECT_FALSE(isLowerHex("00ff", 6));
}

}  // namespace
}  // namespace fivebar::link
