#include "core/link/frame.hpp"

#include <stdexcept>
#include <string>

#include "core/common/crc32.hpp"

namespace fivebar::link {

FrameHeader parseHeader(ByteView header) {
  FrameHeader h;
  h.version = header[4];
  h.type = header[5];
  h.flags = loadLittleEndian<std::uint16_t>(header.data() + 6);
  h.sequence = loadLittleEndian<std::uint32_t>(header.data() + 8);
  h.payloadLength = loadLittleEndian<std::uint32_t>(header.data() + 12);
  h.crc = loadLittleEndian<std::uint32_t>(header.data() + 16);
  return h;
}

std::uint32_t frameCrc(ByteView header, ByteView payload) {
  return crc32(payload, crc32(header.first(16)));
}

Bytes encodeFrame(std::uint8_t type, std::uint32_t sequence, ByteView payload,
                  std::uint16_t flags) {
  if (payload.size() > kMaxPayloadSize) {
    throw std::length_error("encodeFrame: expected a payload of at most " +
                            std::to_string(kMaxPayloadSize) + " bytes, got " +
                            std::to_string(payload.size()));
  }
  Bytes out;
  out.reserve(kHeaderSize + payload.size());
  ByteWriter w(out);
  w.bytes(kMagic);
  w.u8(kProtocolVersion);
  w.u8(type);
  w.u16(flags);
  w.u32(sequence);
  w.u32(static_cast<std::uint32_t>(payload.size()));
  w.u32(frameCrc(out, payload));
  w.bytes(payload);
  return out;
}

Bytes encodeFrame(MessageType type, std::uint32_t sequence, ByteView payload, std::uint16_t flags) {
  return encodeFrame(static_cast<std::uint8_t>(type), sequence, payload, flags);
}

Bytes encodeFrame(const Frame& frame) {
  return encodeFrame(frame.type, frame.sequence, frame.payload, frame.flags);
}

}  // namespace fivebar::link
