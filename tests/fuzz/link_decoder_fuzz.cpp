// libFuzzer target: FrameDecoder and decodeMessage on arbitrary bytes. Crashes, sanitizer
// reports, escaping exceptions and broken invariants abort the run:
//  - every error has a specified code and a message; only UNSUPPORTED_VERSION is fatal;
//  - a decoder that failed reports nothing more;
//  - a message that decodes re-encodes without throwing and decodes to the same value.

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "core/link/frame_decoder.hpp"
#include "core/link/message.hpp"
#include "core/link/telemetry_gap.hpp"
#include "tests/fuzz/link_fuzz_input.hpp"

namespace {

using namespace fivebar::link;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "link_decoder_fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

TelemetryGapDetector gapDetector;

void checkMessage(const Frame& frame) {
  Decoded<Message> decoded = decodeMessage(frame);
  if (!decoded.ok()) {
    const ErrorCode code = decoded.error().code;
    if (code != ErrorCode::kBadPayload && code != ErrorCode::kUnknownType) {
      fail("decodeMessage gave an unspecified error code", decoded.error().message);
    }
    if (decoded.error().message.empty()) fail("decodeMessage", "empty error message");
    return;
  }
  const Message& message = decoded.value();
  if (messageTypeOf(message) != *frame.messageType()) {
    fail("decodeMessage", "decoded type differs from the frame type");
  }
  if (const auto* t = std::get_if<Telemetry>(&message)) {
    gapDetector.observe(*t);
  }
  Bytes again;
  try {
    again = encodeMessage(message, frame.sequence);
  } catch (const std::exception& e) {
    fail("a decoded message did not re-encode", e.what());
  }
  FrameDecoder decoder;
  decoder.feed(again);
  auto event = decoder.next();
  if (!event || !std::holds_alternative<Frame>(*event)) {
    fail("re-encoded frame", "did not decode as a frame");
  }
  Decoded<Message> redecoded = decodeMessage(std::get<Frame>(*event));
  if (!redecoded.ok()) fail("re-encoded message did not decode", redecoded.error().message);
  if (!(redecoded.value() == message)) fail("round trip", "decode(encode(m)) != m");
}

void checkError(const FrameError& error, const FrameDecoder& decoder) {
  switch (error.code) {
    case ErrorCode::kBadMagic:
    case ErrorCode::kBadChecksum:
    case ErrorCode::kFrameTooLarge:
      if (error.fatal) fail("recoverable framing error marked fatal", error.message);
      break;
    case ErrorCode::kUnsupportedVersion:
      if (!error.fatal || !decoder.failed()) fail("version error not fatal", error.message);
      break;
    default:
      fail("FrameDecoder gave an unspecified error code", error.message);
  }
  if (error.message.empty()) fail("FrameDecoder", "empty error message");
  if (error.streamOffset > decoder.bytesFed()) fail("FrameDecoder", "offset beyond the stream");
}

void drain(FrameDecoder& decoder) {
  while (auto event = decoder.next()) {
    if (const Frame* frame = std::get_if<Frame>(&*event)) {
      if (frame->payload.size() + kHeaderSize > decoder.maxFrameSize()) {
        fail("FrameDecoder", "frame above the limit");
      }
      checkMessage(*frame);
    } else {
      checkError(std::get<FrameError>(*event), decoder);
    }
  }
  if (decoder.bufferedBytes() > decoder.bytesFed()) fail("FrameDecoder", "buffer accounting");
}

void streamMode(std::uint8_t mode, ByteView input) {
  FrameDecoder decoder((mode & fuzz::kSmallLimit) != 0 ? 4096 : kMaxFrameSize);
  const std::size_t step = ((mode >> 1) & 0x3F) + 1;
  std::size_t pos = 0;
  std::size_t i = 0;
  while (pos < input.size()) {
    // Chunk sizes cycle through step, 1, 2*step, ... to vary the split points.
    const std::size_t want = (i % 3 == 1) ? 1 : step * (1 + i % 3);
    const std::size_t n = std::min(want, input.size() - pos);
    decoder.feed(input.subspan(pos, n));
    pos += n;
    ++i;
    drain(decoder);
  }
  const bool failed = decoder.failed();
  if (auto error = decoder.finish()) {
    if (failed || error->code != ErrorCode::kTruncated || !error->fatal) {
      fail("finish() gave an unexpected error", error->message);
    }
  }
}

void payloadMode(ByteView input) {
  if (input.empty()) return;
  Frame frame;
  frame.type = input[0];
  frame.sequence = 1;
  frame.payload.assign(input.begin() + 1, input.end());
  checkMessage(frame);
  FrameDecoder decoder;
  decoder.feed(encodeFrame(frame));
  drain(decoder);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const ByteView input(data + 1, size - 1);
  try {
    if ((data[0] & fuzz::kPayloadMode) != 0) {
      payloadMode(input);
    } else {
      streamMode(data[0], input);
    }
  } catch (const std::exception& e) {
    fail("exception escaped the decoder", e.what());
  }
  return 0;
}
