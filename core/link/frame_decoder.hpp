#pragma once
// Incremental decoder of the byte stream of a link connection: feed() what the socket gave,
// then next() until it returns nothing. Never throws on any input, never allocates more than
// one maximum frame for a payload (length fields are checked before anything is allocated).
//
// Error handling (docs/link-protocol.md, "Receiving frames"):
//  - bad magic, a payload length above the maximum, a CRC mismatch: one error is reported, then
//    the decoder resynchronises: it drops the first byte of the bad frame and scans for the next
//    magic. While resynchronising, candidates that fail any check are skipped silently, so one
//    incident gives one error. The endpoint decides whether to go on or close.
//  - a protocol version other than 1 where a frame is expected (not while resynchronising):
//    fatal; the decoder stops and the connection must be closed.
//  - a truncated frame is not an error until finish() says the stream ended.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "core/link/byte_io.hpp"
#include "core/link/error_code.hpp"
#include "core/link/frame.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link {

struct FrameError {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;
  /// Offset in the stream (bytes fed since construction or reset) of the first byte concerned.
  std::uint64_t streamOffset = 0;
  /// True when the decoder has stopped: the connection must be closed.
  bool fatal = false;

  bool operator==(const FrameError&) const = default;
};

using DecoderEvent = std::variant<Frame, FrameError>;

class FrameDecoder {
 public:
  /// maxFrameSize (header included) is clamped to [kHeaderSize, kMaxFrameSize].
  explicit FrameDecoder(std::size_t maxFrameSize = kMaxFrameSize);

  /// Appends received bytes. Ignored after a fatal error.
  void feed(ByteView bytes);
  void feed(std::string_view bytes);
  /// The next complete frame or error; nullopt when more bytes are needed (or after a fatal
  /// error has been returned once).
  std::optional<DecoderEvent> next();
  /// The stream has ended: reports a TRUNCATED error if a frame was started but not completed.
  /// Call after next() returned nullopt. Discards what is buffered.
  std::optional<FrameError> finish();
  /// Back to the state of a new decoder (new connection).
  void reset();

  bool failed() const { return failed_; }
  bool resynchronising() const { return resync_; }
  std::size_t bufferedBytes() const { return buffer_.size() - pos_; }
  std::uint64_t bytesFed() const { return base_ + buffer_.size(); }
  /// Bytes dropped while looking for a frame start.
  std::uint64_t bytesSkipped() const { return skipped_; }
  std::size_t maxFrameSize() const { return maxPayload_ + kHeaderSize; }

 private:
  enum class Check { kNeedMore, kFrame, kBadMagic, kBadVersion, kTooLarge, kBadCrc };

  Check inspect(FrameHeader& header) const;
  bool scanToMagic();
  void drop(std::size_t n);
  void compact();
  std::uint64_t offset() const { return base_ + pos_; }

  std::size_t maxPayload_;
  Bytes buffer_;
  std::size_t pos_ = 0;
  std::uint64_t base_ = 0;
  std::uint64_t skipped_ = 0;
  bool resync_ = false;
  bool failed_ = false;
};

}  // namespace fivebar::link
