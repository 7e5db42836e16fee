#pragma once
// Little-endian reading and writing of the fixed-layout fields of the link protocol.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "core/common/bytes.hpp"

namespace fivebar::link {

using fivebar::asBytes;
using fivebar::asText;
using fivebar::Bytes;
using fivebar::ByteView;

/// Appends little-endian fields to a byte vector.
class ByteWriter {
 public:
  explicit ByteWriter(Bytes& out) : out_(out) {}
  void u8(std::uint8_t value);
  void u16(std::uint16_t value);
  void u32(std::uint32_t value);
  void u64(std::uint64_t value);
  /// IEEE 754 binary64, little-endian.
  void f64(double value);
  void bytes(ByteView value);
  void text(std::string_view value);

 private:
  Bytes& out_;
};

/// Reads little-endian fields from a byte view. Every read checks the bounds and returns false,
/// leaving the output untouched, when fewer bytes remain than the field needs.
class ByteReader {
 public:
  explicit ByteReader(ByteView in) : in_(in) {}
  bool u8(std::uint8_t& value);
  bool u16(std::uint16_t& value);
  bool u32(std::uint32_t& value);
  bool u64(std::uint64_t& value);
  bool f64(double& value);
  /// The next n bytes, without copying.
  bool bytes(std::size_t n, ByteView& value);
  /// Everything not read yet; afterwards nothing remains.
  ByteView rest();
  std::size_t remaining() const { return in_.size() - pos_; }

 private:
  ByteView in_;
  std::size_t pos_ = 0;
};

/// Little-endian load of an unsigned integer of sizeof(T) bytes; p must point to that many.
template <typename T>
T loadLittleEndian(const std::uint8_t* p) {
  T value = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    value = static_cast<T>(value | (static_cast<T>(p[i]) << (8 * i)));
  }
  return value;
}

}  // namespace fivebar::link
