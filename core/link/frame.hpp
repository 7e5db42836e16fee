#pragma once
// One frame of the link: the 20-byte header and the payload it checks.
//
//   offset size field
//        0    4 magic 'F' 'B' 'L' 'K'
//        4    1 protocol version (1)
//        5    1 message type
//        6    2 flags (reserved: sent as 0, ignored on receipt)
//        8    4 sequence number (per direction, +1 per frame, from 0, wrapping)
//       12    4 payload length (at most kMaxPayloadSize)
//       16    4 CRC-32 of header bytes 0..15 followed by the payload
// All integers little-endian.

#include <cstdint>
#include <optional>

#include "core/link/byte_io.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link {

struct FrameHeader {
  std::uint8_t version = 0;
  std::uint8_t type = 0;
  std::uint16_t flags = 0;
  std::uint32_t sequence = 0;
  std::uint32_t payloadLength = 0;
  std::uint32_t crc = 0;
};

/// The fields of a header (no checks). Precondition: header.size() >= kHeaderSize.
FrameHeader parseHeader(ByteView header);
/// CRC-32 of header bytes 0..15 followed by the payload. Precondition: header.size() >= 16.
std::uint32_t frameCrc(ByteView header, ByteView payload);

/// A frame whose magic, version, length and CRC were checked. The type is kept raw because a
/// valid frame may carry a type that version 1 does not define (decodeMessage reports it).
struct Frame {
  std::uint8_t type = 0;
  std::uint16_t flags = 0;
  std::uint32_t sequence = 0;
  Bytes payload;

  std::optional<MessageType> messageType() const { return toMessageType(type); }
  bool operator==(const Frame&) const = default;
};

/// Header + payload with the CRC filled in. Throws std::length_error for a payload above
/// kMaxPayloadSize (a frame no receiver would accept).
Bytes encodeFrame(std::uint8_t type, std::uint32_t sequence, ByteView payload,
                  std::uint16_t flags = 0);
Bytes encodeFrame(MessageType type, std::uint32_t sequence, ByteView payload,
                  std::uint16_t flags = 0);
Bytes encodeFrame(const Frame& frame);

}  // namespace fivebar::link
