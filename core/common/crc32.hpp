#pragma once
// CRC-32 of the link frames: the IEEE 802.3 / zlib CRC (reflected polynomial 0xEDB88320,
// initial value and final XOR 0xFFFFFFFF). Check value: crc32("123456789") == 0xCBF43926.
//
// Hand-written (a table built at compile time) rather than zlib's crc32 so that the codec and
// its fuzz target need no further library; the result is bit-identical to zlib's crc32().

#include <cstdint>

#include "core/common/bytes.hpp"

namespace fivebar {

/// CRC-32 of `data`, continuing from `crc` (the CRC of the bytes before; 0 to start).
/// crc32(b, crc32(a)) == crc32(a followed by b), as with zlib.
std::uint32_t crc32(ByteView data, std::uint32_t crc = 0);

}  // namespace fivebar
