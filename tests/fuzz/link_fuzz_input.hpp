#pragma once
// Layout of a fuzz input for link_decoder_fuzz (shared with the corpus writer):
//   byte 0, bit 0 = 0: stream mode. Bits 1..7 choose the chunk sizes the rest is fed in, and
//                      bit 7 a small decoder limit (4 KiB frames) instead of 1 MiB.
//   byte 0, bit 0 = 1: payload mode. Byte 1 is a message type, the rest its payload, decoded
//                      directly (a fuzzer rarely forges a valid CRC-32, so this reaches the
//                      payload decoders) and then framed and streamed.

#include <cstdint>

namespace fivebar::link::fuzz {

inline constexpr std::uint8_t kPayloadMode = 0x01;
inline constexpr std::uint8_t kSmallLimit = 0x80;

}  // namespace fivebar::link::fuzz
