#include "core/link/byte_io.hpp"

#include <bit>

namespace fivebar::link {

namespace {

template <typename T>
void store(Bytes& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
  }
}

}  // namespace

void ByteWriter::u8(std::uint8_t value) {
  out_.push_back(value);
}
void ByteWriter::u16(std::uint16_t value) {
  store(out_, value);
}
void ByteWriter::u32(std::uint32_t value) {
  store(out_, value);
}
void ByteWriter::u64(std::uint64_t value) {
  store(out_, value);
}
void ByteWriter::f64(double value) {
  store(out_, std::bit_cast<std::uint64_t>(value));
}
void ByteWriter::bytes(ByteView value) {
  out_.insert(out_.end(), value.begin(), value.end());
}
void ByteWriter::text(std::string_view value) {
  bytes(asBytes(value));
}

namespace {

template <typename T>
bool load(ByteView in, std::size_t& pos, T& value) {
  if (in.size() - pos < sizeof(T)) {
    return false;
  }
  value = loadLittleEndian<T>(in.data() + pos);
  pos += sizeof(T);
  return true;
}

}  // namespace

bool ByteReader::u8(std::uint8_t& value) {
  return load(in_, pos_, value);
}
bool ByteReader::u16(std::uint16_t& value) {
  return load(in_, pos_, value);
}
bool ByteReader::u32(std::uint32_t& value) {
  return load(in_, pos_, value);
}
bool ByteReader::u64(std::uint64_t& value) {
  return load(in_, pos_, value);
}

bool ByteReader::f64(double& value) {
  std::uint64_t bits = 0;
  if (!load(in_, pos_, bits)) {
    return false;
  }
  value = std::bit_cast<double>(bits);
  return true;
}

bool ByteReader::bytes(std::size_t n, ByteView& value) {
  if (remaining() < n) {
    return false;
  }
  value = in_.subspan(pos_, n);
  pos_ += n;
  return true;
}

ByteView ByteReader::rest() {
  ByteView value = in_.subspan(pos_);
  pos_ = in_.size();
  return value;
}

}  // namespace fivebar::link
