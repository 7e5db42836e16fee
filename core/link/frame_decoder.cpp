#include "core/link/frame_decoder.hpp"

#include <algorithm>

#include "core/common/hex.hpp"

namespace fivebar::link {

namespace {

constexpr std::size_t kCompactThreshold = 64 * 1024;

std::string hex32(std::uint32_t v) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s = "0x00000000";
  for (int i = 0; i < 8; ++i) {
    s[9 - i] = kDigits[(v >> (4 * i)) & 0xF];
  }
  return s;
}

std::string spacedHex(ByteView bytes) {
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (i > 0) out.push_back(' ');
    out += toHex(bytes.subspan(i, 1));
  }
  return out;
}

std::string typeLabel(std::uint8_t type) {
  const auto known = toMessageType(type);
  std::string label = known ? std::string(messageTypeName(*known)) : std::string("type");
  return label + " (type 0x" + hex32(type).substr(8) + ")";
}

}  // namespace

FrameDecoder::FrameDecoder(std::size_t maxFrameSize)
    : maxPayload_(std::clamp(maxFrameSize, kHeaderSize, kMaxFrameSize) - kHeaderSize) {}

void FrameDecoder::feed(ByteView bytes) {
  if (failed_) {
    return;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

void FrameDecoder::feed(std::string_view bytes) {
  feed(asBytes(bytes));
}

void FrameDecoder::reset() {
  buffer_.clear();
  pos_ = 0;
  base_ = 0;
  skipped_ = 0;
  resync_ = false;
  failed_ = false;
}

void FrameDecoder::drop(std::size_t n) {
  pos_ += n;
  skipped_ += n;
}

void FrameDecoder::compact() {
  if (pos_ == buffer_.size()) {
    base_ += pos_;
    buffer_.clear();
    pos_ = 0;
  } else if (pos_ >= kCompactThreshold && pos_ * 2 >= buffer_.size()) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(pos_));
    base_ += pos_;
    pos_ = 0;
  }
}

FrameDecoder::Check FrameDecoder::inspect(FrameHeader& header) const {
  const std::size_t avail = buffer_.size() - pos_;
  const std::uint8_t* p = buffer_.data() + pos_;
  const std::size_t magicBytes = std::min(avail, kMagic.size());
  if (!std::equal(p, p + magicBytes, kMagic.begin())) {
    return Check::kBadMagic;
  }
  if (avail < kMagic.size() + 1) {
    return Check::kNeedMore;
  }
  if (p[4] != kProtocolVersion) {
    return Check::kBadVersion;
  }
  // The length field (bytes 12..15) is judged as soon as it is there, before the CRC.
  if (avail < 16) {
    return Check::kNeedMore;
  }
  header.type = p[5];
  header.payloadLength = loadLittleEndian<std::uint32_t>(p + 12);
  if (header.payloadLength > maxPayload_) {
    return Check::kTooLarge;
  }
  if (avail < kHeaderSize) {
    return Check::kNeedMore;
  }
  header = parseHeader(ByteView(p, kHeaderSize));
  if (avail < kHeaderSize + header.payloadLength) {
    return Check::kNeedMore;
  }
  const ByteView payload(p + kHeaderSize, header.payloadLength);
  if (frameCrc(ByteView(p, kHeaderSize), payload) != header.crc) {
    return Check::kBadCrc;
  }
  return Check::kFrame;
}

bool FrameDecoder::scanToMagic() {
  const auto begin = buffer_.begin() + static_cast<std::ptrdiff_t>(pos_);
  const auto found = std::search(begin, buffer_.end(), kMagic.begin(), kMagic.end());
  if (found != buffer_.end()) {
    drop(static_cast<std::size_t>(found - begin));
    return true;
  }
  // Keep the longest tail that could be the start of a magic split across feeds.
  const std::size_t avail = buffer_.size() - pos_;
  std::size_t keep = std::min(avail, kMagic.size() - 1);
  while (keep > 0 && !std::equal(buffer_.end() - static_cast<std::ptrdiff_t>(keep), buffer_.end(),
                                 kMagic.begin())) {
    --keep;
  }
  drop(avail - keep);
  return false;
}

std::optional<DecoderEvent> FrameDecoder::next() {
  while (!failed_) {
    if (resync_ && !scanToMagic()) {
      compact();
      return std::nullopt;
    }
    if (buffer_.size() == pos_) {
      compact();
      return std::nullopt;
    }
    FrameHeader header;
    const Check check = inspect(header);
    const std::uint64_t at = offset();
    switch (check) {
      case Check::kNeedMore:
        compact();
        return std::nullopt;
      case Check::kFrame: {
        resync_ = false;
        const std::uint8_t* p = buffer_.data() + pos_ + kHeaderSize;
        Frame frame;
        frame.type = header.type;
        frame.flags = header.flags;
        frame.sequence = header.sequence;
        frame.payload.assign(p, p + header.payloadLength);
        pos_ += kHeaderSize + header.payloadLength;
        compact();
        return DecoderEvent(std::move(frame));
      }
      case Check::kBadMagic: {
        // Only reached when in step: while resynchronising, the scan stops at a magic.
        const std::size_t n = std::min(bufferedBytes(), kMagic.size());
        resync_ = true;
        return DecoderEvent(FrameError{ErrorCode::kBadMagic,
                                       "expected magic 46 42 4c 4b ('FBLK') at stream offset " +
                                           std::to_string(at) + ", got " +
                                           spacedHex(ByteView(buffer_.data() + pos_, n)) +
                                           "; skipping to the next magic",
                                       at, false});
      }
      case Check::kBadVersion:
        if (resync_) {
          drop(1);
          continue;
        }
        {
          const std::uint8_t version = buffer_[pos_ + 4];
          failed_ = true;
          base_ += buffer_.size();
          buffer_.clear();
          pos_ = 0;
          return DecoderEvent(
              FrameError{ErrorCode::kUnsupportedVersion,
                         "expected protocol version " + std::to_string(kProtocolVersion) +
                             " at stream offset " + std::to_string(at + 4) + ", got " +
                             std::to_string(version) + "; the connection must be closed",
                         at + 4, true});
        }
      case Check::kTooLarge:
      case Check::kBadCrc: {
        const bool quiet = resync_;
        if (quiet) {
          drop(1);
          continue;
        }
        FrameError error{ErrorCode::kFrameTooLarge, {}, at, false};
        if (check == Check::kTooLarge) {
          error.message = "expected a payload length of at most " + std::to_string(maxPayload_) +
                          " bytes (frame limit " + std::to_string(maxFrameSize()) + ") in the " +
                          typeLabel(header.type) + " frame at stream offset " + std::to_string(at) +
                          ", got " + std::to_string(header.payloadLength) + "; resynchronising";
        } else {
          const std::uint8_t* p = buffer_.data() + pos_;
          const std::uint32_t actual =
              frameCrc(ByteView(p, kHeaderSize), ByteView(p + kHeaderSize, header.payloadLength));
          error.code = ErrorCode::kBadChecksum;
          error.message =
              "expected CRC-32 " + hex32(actual) + " for the " + typeLabel(header.type) +
              " frame (sequence " + std::to_string(header.sequence) + ", " +
              std::to_string(header.payloadLength) + " payload bytes) at stream offset " +
              std::to_string(at) + ", got " + hex32(header.crc) + "; resynchronising";
        }
        resync_ = true;
        drop(1);
        return DecoderEvent(std::move(error));
      }
    }
  }
  return std::nullopt;
}

std::optional<FrameError> FrameDecoder::finish() {
  std::optional<FrameError> error;
  const std::size_t avail = bufferedBytes();
  if (!failed_ && !resync_ && avail > 0) {
    std::string expected;
    if (avail < kHeaderSize) {
      expected = "a " + std::to_string(kHeaderSize) + "-byte frame header";
    } else {
      const FrameHeader header = parseHeader(ByteView(buffer_.data() + pos_, kHeaderSize));
      expected = "a " + std::to_string(kHeaderSize + header.payloadLength) + "-byte " +
                 typeLabel(header.type) + " frame";
    }
    error = FrameError{ErrorCode::kTruncated,
                       "expected " + expected + " at stream offset " + std::to_string(offset()) +
                           ", got only " + std::to_string(avail) +
                           " bytes before the end of the stream",
                       offset(), true};
  }
  base_ += buffer_.size();
  buffer_.clear();
  pos_ = 0;
  return error;
}

}  // namespace fivebar::link
