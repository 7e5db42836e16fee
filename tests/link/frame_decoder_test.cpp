#include <gtest/gtest.h>

#include <random>

#include "core/common/crc32.hpp"
#include "core/common/hex.hpp"
#include "core/link/frame_decoder.hpp"
#include "core/link/message.hpp"
#include "sample_messages.hpp"

namespace fivebar::link {
namespace {

std::vector<DecoderEvent> drain(FrameDecoder& decoder) {
  std::vector<DecoderEvent> events;
  while (auto event = decoder.next()) {
    events.push_back(std::move(*event));
  }
  return events;
}

std::vector<DecoderEvent> decodeAll(const Bytes& stream) {
  FrameDecoder decoder;
  decoder.feed(stream);
  return drain(decoder);
}

std::vector<Frame> framesOf(const std::vector<DecoderEvent>& events) {
  std::vector<Frame> frames;
  for (const auto& e : events) {
    if (const Frame* f = std::get_if<Frame>(&e)) frames.push_back(*f);
  }
  return frames;
}

std::vector<FrameError> errorsOf(const std::vector<DecoderEvent>& events) {
  std::vector<FrameError> errors;
  for (const auto& e : events) {
    if (const FrameError* f = std::get_if<FrameError>(&e)) errors.push_back(*f);
  }
  return errors;
}

/// Every sample message, sequence numbers 0, 1, 2, ...
Bytes sampleStream(std::vector<Frame>* frames = nullptr) {
  Bytes stream;
  std::uint32_t seq = 0;
  for (const Message& m : test::sampleMessages()) {
    const Bytes bytes = encodeMessage(m, seq);
    if (frames != nullptr) {
      frames->push_back(Frame{bytes[5], 0, seq, Bytes(bytes.begin() + kHeaderSize, bytes.end())});
    }
    stream.insert(stream.end(), bytes.begin(), bytes.end());
    ++seq;
  }
  return stream;
}

void append(Bytes& to, const Bytes& from) {
  to.insert(to.end(), from.begin(), from.end());
}

TEST(LinkFrame, HeaderLayoutIsLittleEndian) {
  const Bytes frame = encodeFrame(MessageType::kHeartbeat, 0x01020304, Bytes(16, 0xAB), 0x0506);
  ASSERT_EQ(frame.size(), kHeaderSize + 16);
  EXPECT_EQ(Bytes(frame.begin(), frame.begin() + 16),
            (Bytes{'F', 'B', 'L', 'K', 1, 0x05, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01, 16, 0, 0, 0}));
  const std::uint32_t crc =
      crc32(ByteView(frame).subspan(kHeaderSize), crc32(ByteView(frame).first(16)));
  EXPECT_EQ(parseHeader(frame).crc, crc);
  EXPECT_EQ(frame[16], crc & 0xFF);
  EXPECT_EQ(frame[19], crc >> 24);
}

TEST(LinkFrame, SpecificationExampleBytes) {
  // docs/link-protocol.md, "Examples": GET_PARAMS with sequence 3, HEARTBEAT with sequence 7.
  EXPECT_EQ(toHex(GetParams{}.encode(3)), "46424c4b01130000030000000000000035bf1fe0");
  EXPECT_EQ(toHex(Heartbeat{1000000, 0}.encode(7)),
            "46424c4b0105000007000000100000008c7d975e40420f00000000000000000000000000");
}

TEST(LinkFrameDecoder, DecodesAStreamOfEveryMessage) {
  std::vector<Frame> expected;
  const Bytes stream = sampleStream(&expected);
  const auto events = decodeAll(stream);
  EXPECT_TRUE(errorsOf(events).empty());
  EXPECT_EQ(framesOf(events), expected);
}

TEST(LinkFrameDecoder, SplitAtEveryByteBoundary) {
  std::vector<Frame> expected;
  const Bytes stream = sampleStream(&expected);
  for (std::size_t k = 0; k <= stream.size(); ++k) {
    FrameDecoder decoder;
    decoder.feed(ByteView(stream).first(k));
    auto events = drain(decoder);
    decoder.feed(ByteView(stream).subspan(k));
    for (auto& e : drain(decoder)) events.push_back(std::move(e));
    ASSERT_TRUE(errorsOf(events).empty()) << "split at " << k;
    ASSERT_EQ(framesOf(events), expected) << "split at " << k;
    EXPECT_FALSE(decoder.finish().has_value());
  }
}

TEST(LinkFrameDecoder, OneByteAtATime) {
  std::vector<Frame> expected;
  const Bytes stream = sampleStream(&expected);
  FrameDecoder decoder;
  std::vector<DecoderEvent> events;
  for (std::uint8_t byte : stream) {
    decoder.feed(ByteView(&byte, 1));
    for (auto& e : drain(decoder)) events.push_back(std::move(e));
  }
  EXPECT_EQ(framesOf(events), expected);
  EXPECT_EQ(decoder.bytesFed(), stream.size());
  EXPECT_EQ(decoder.bytesSkipped(), 0u);
}

TEST(LinkFrameDecoder, BadMagicResynchronisesOnTheNextFrame) {
  Bytes stream = {'G', 'E', 'T', ' ', '/', ' ', 'H', 'T', 'T', 'P'};
  const Bytes good = Heartbeat{5, 6}.encode(0);
  append(stream, good);
  const auto events = decodeAll(stream);
  ASSERT_EQ(events.size(), 2u);
  const auto& error = std::get<FrameError>(events[0]);
  EXPECT_EQ(error.code, ErrorCode::kBadMagic);
  EXPECT_FALSE(error.fatal);
  EXPECT_EQ(error.streamOffset, 0u);
  EXPECT_EQ(error.message,
            "expected magic 46 42 4c 4b ('FBLK') at stream offset 0, got 47 45 54 20; skipping "
            "to the next magic");
  EXPECT_EQ(std::get<Frame>(events[1]).type, static_cast<std::uint8_t>(MessageType::kHeartbeat));
}

TEST(LinkFrameDecoder, BadMagicIsSeenFromTheFirstWrongByte) {
  FrameDecoder decoder;
  decoder.feed(std::string_view("FB"));
  EXPECT_FALSE(decoder.next().has_value());
  decoder.feed(std::string_view("x"));
  auto event = decoder.next();
  ASSERT_TRUE(event.has_value());
  EXPECT_EQ(std::get<FrameError>(*event).code, ErrorCode::kBadMagic);
  EXPECT_TRUE(decoder.resynchronising());
}

TEST(LinkFrameDecoder, BadChecksumIsReportedAndTheNextFrameRecovered) {
  Bytes stream = Heartbeat{1, 2}.encode(0);
  stream[kHeaderSize + 3] ^= 0x40;  // flip one payload bit
  append(stream, Heartbeat{3, 4}.encode(1));
  const auto events = decodeAll(stream);
  ASSERT_EQ(events.size(), 2u);
  const auto& error = std::get<FrameError>(events[0]);
  EXPECT_EQ(error.code, ErrorCode::kBadChecksum);
  EXPECT_FALSE(error.fatal);
  EXPECT_NE(error.message.find("for the HEARTBEAT (type 0x05) frame (sequence 0, 16 payload "
                               "bytes) at stream offset 0, got 0x"),
            std::string::npos)
      << error.message;
  EXPECT_EQ(std::get<Frame>(events[1]).sequence, 1u);
}

TEST(LinkFrameDecoder, CorruptHeaderFieldsAreCaughtByTheCrc) {
  for (std::size_t byte : {5u, 6u, 8u, 11u, 16u, 19u}) {
    Bytes stream = State{}.encode(7);
    stream[byte] ^= 0x01;
    append(stream, State{}.encode(8));
    const auto events = decodeAll(stream);
    const auto errors = errorsOf(events);
    ASSERT_EQ(errors.size(), 1u) << byte;
    EXPECT_EQ(errors[0].code, ErrorCode::kBadChecksum) << byte;
    ASSERT_EQ(framesOf(events).size(), 1u) << byte;
    EXPECT_EQ(framesOf(events)[0].sequence, 8u);
  }
}

TEST(LinkFrameDecoder, OversizeLengthIsRejectedBeforeAllocating) {
  Bytes stream = encodeFrame(MessageType::kSetParams, 0, {});
  stream[12] = 0xFF;  // payload length 0xFFFFFFFF
  stream[13] = 0xFF;
  stream[14] = 0xFF;
  stream[15] = 0xFF;
  FrameDecoder decoder;
  decoder.feed(ByteView(stream).first(16));
  auto event = decoder.next();
  ASSERT_TRUE(event.has_value());
  const auto& error = std::get<FrameError>(*event);
  EXPECT_EQ(error.code, ErrorCode::kFrameTooLarge);
  EXPECT_EQ(error.message,
            "expected a payload length of at most 1048556 bytes (frame limit 1048576) in the "
            "SET_PARAMS (type 0x10) frame at stream offset 0, got 4294967295; resynchronising");
  EXPECT_FALSE(error.fatal);
  EXPECT_LT(decoder.bufferedBytes(), 16u);
}

TEST(LinkFrameDecoder, LengthOneAboveTheLimitIsTooLarge) {
  FrameDecoder small(1024);
  EXPECT_EQ(small.maxFrameSize(), 1024u);
  const Bytes fits = encodeFrame(MessageType::kSetParams, 0, Bytes(1024 - kHeaderSize, '{'));
  const Bytes over = encodeFrame(MessageType::kSetParams, 1, Bytes(1024 - kHeaderSize + 1, '{'));
  small.feed(fits);
  auto events = drain(small);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<Frame>(events[0]));
  small.feed(over);
  events = drain(small);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(std::get<FrameError>(events[0]).code, ErrorCode::kFrameTooLarge);
  EXPECT_EQ(FrameDecoder(1).maxFrameSize(), kHeaderSize);
  EXPECT_EQ(FrameDecoder(1u << 30).maxFrameSize(), kMaxFrameSize);
}

TEST(LinkFrameDecoder, UnsupportedVersionIsFatal) {
  Bytes stream = Heartbeat{}.encode(0);
  stream[4] = 2;
  append(stream, Heartbeat{}.encode(1));
  FrameDecoder decoder;
  decoder.feed(stream);
  auto events = drain(decoder);
  ASSERT_EQ(events.size(), 1u);
  const auto& error = std::get<FrameError>(events[0]);
  EXPECT_EQ(error.code, ErrorCode::kUnsupportedVersion);
  EXPECT_TRUE(error.fatal);
  EXPECT_EQ(error.message,
            "expected protocol version 1 at stream offset 4, got 2; the connection must be "
            "closed");
  EXPECT_TRUE(decoder.failed());
  decoder.feed(Heartbeat{}.encode(2));
  EXPECT_FALSE(decoder.next().has_value());
  EXPECT_FALSE(decoder.finish().has_value());
  decoder.reset();
  decoder.feed(Heartbeat{}.encode(0));
  EXPECT_EQ(framesOf(drain(decoder)).size(), 1u);
}

TEST(LinkFrameDecoder, WrongVersionWhileResynchronisingIsSkipped) {
  Bytes stream = {0x00, 0x01};
  Bytes v2 = Heartbeat{}.encode(0);
  v2[4] = 2;
  append(stream, v2);
  append(stream, Heartbeat{}.encode(1));
  const auto events = decodeAll(stream);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(std::get<FrameError>(events[0]).code, ErrorCode::kBadMagic);
  EXPECT_EQ(std::get<Frame>(events[1]).sequence, 1u);
}

TEST(LinkFrameDecoder, TruncatedFrameIsReportedAtTheEndOfTheStream) {
  const Bytes frame = Heartbeat{1, 2}.encode(0);
  for (std::size_t n = 1; n < frame.size(); ++n) {
    FrameDecoder decoder;
    decoder.feed(ByteView(frame).first(n));
    EXPECT_FALSE(decoder.next().has_value()) << n;
    auto error = decoder.finish();
    ASSERT_TRUE(error.has_value()) << n;
    EXPECT_EQ(error->code, ErrorCode::kTruncated);
    EXPECT_TRUE(error->fatal);
    if (n < kHeaderSize) {
      EXPECT_EQ(error->message, "expected a 20-byte frame header at stream offset 0, got only " +
                                    std::to_string(n) + " bytes before the end of the stream");
    } else {
      EXPECT_EQ(error->message,
                "expected a 36-byte HEARTBEAT (type 0x05) frame at stream offset 0, got only " +
                    std::to_string(n) + " bytes before the end of the stream");
    }
    EXPECT_EQ(decoder.bufferedBytes(), 0u);
  }
}

TEST(LinkFrameDecoder, MagicSplitAcrossFeedsDuringResync) {
  const Bytes good = Heartbeat{9, 9}.encode(4);
  FrameDecoder decoder;
  decoder.feed(std::string_view("junk-junk-F"));
  auto events = drain(decoder);
  ASSERT_EQ(events.size(), 1u);
  decoder.feed(std::string_view("BL"));
  EXPECT_TRUE(drain(decoder).empty());
  EXPECT_LE(decoder.bufferedBytes(), 3u);
  decoder.feed(ByteView(good).subspan(0));
  events = drain(decoder);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(std::get<Frame>(events[0]).sequence, 4u);
  EXPECT_EQ(decoder.bytesSkipped(), 13u);  // "junk-junk-" and the first "FBL"
}

TEST(LinkFrameDecoder, RandomStreamsGiveOneBadMagicAndNoFrame) {
  std::mt19937 rng(20240601);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> length(1, 8192);
  for (int round = 0; round < 200; ++round) {
    Bytes stream(length(rng));
    for (auto& b : stream) b = static_cast<std::uint8_t>(byte(rng));
    if (stream[0] == 'F') stream[0] = 'x';
    FrameDecoder decoder;
    std::vector<DecoderEvent> events;
    std::size_t pos = 0;
    while (pos < stream.size()) {
      const std::size_t n = std::min(stream.size() - pos, length(rng) % 700 + 1);
      decoder.feed(ByteView(stream).subspan(pos, n));
      pos += n;
      for (auto& e : drain(decoder)) events.push_back(std::move(e));
    }
    ASSERT_EQ(events.size(), 1u) << "round " << round;
    EXPECT_EQ(std::get<FrameError>(events[0]).code, ErrorCode::kBadMagic);
    EXPECT_EQ(std::get<FrameError>(events[0]).streamOffset, 0u);
    EXPECT_FALSE(decoder.finish().has_value());
  }
}

TEST(LinkFrameDecoder, RandomCorruptionNeverCrashesAndKeepsLaterFrames) {
  std::mt19937 rng(77);
  std::vector<Frame> expected;
  const Bytes clean = sampleStream(&expected);
  std::uniform_int_distribution<std::size_t> position(0, clean.size() - 1);
  std::uniform_int_distribution<int> bit(0, 7);
  for (int round = 0; round < 300; ++round) {
    Bytes stream = clean;
    const int flips = 1 + round % 4;
    for (int i = 0; i < flips; ++i) {
      stream[position(rng)] ^= static_cast<std::uint8_t>(1u << bit(rng));
    }
    // A clean trailer after the damage must always come through.
    const Bytes trailer = Heartbeat{0xFEED, 0xBEEF}.encode(999);
    append(stream, trailer);
    FrameDecoder decoder;
    decoder.feed(stream);
    const auto events = drain(decoder);
    for (const FrameError& e : errorsOf(events)) {
      EXPECT_FALSE(e.message.empty());
      EXPECT_TRUE(e.code == ErrorCode::kBadMagic || e.code == ErrorCode::kBadChecksum ||
                  e.code == ErrorCode::kFrameTooLarge || e.code == ErrorCode::kUnsupportedVersion)
          << e.message;
    }
    const auto frames = framesOf(events);
    if (!decoder.failed()) {
      // A frame of up to 1 MiB may still be awaited if a length field was damaged into a
      // large value; feed that much padding of zeros and the trailer again, once per damaged
      // length (after the resynchronisation the next damaged one may be waited for in turn).
      // The bytes it had swallowed are scanned again then: a damaged version byte among them
      // ends the stream (fatal, section 4), later frames are not read.
      if (frames.empty() || frames.back().sequence != 999) {
        std::vector<Frame> more;
        for (int pad = 0;
             pad < flips && !decoder.failed() && (more.empty() || more.back().sequence != 999);
             ++pad) {
          decoder.feed(Bytes(kMaxFrameSize, 0));
          decoder.feed(trailer);
          for (Frame& f : framesOf(drain(decoder))) more.push_back(std::move(f));
        }
        if (!decoder.failed()) {
          ASSERT_FALSE(more.empty()) << "round " << round;
          EXPECT_EQ(more.back().sequence, 999u) << "round " << round;
        }
      }
    }
    for (const Frame& f : frames) {
      // Every frame that passed must decode or give a specified message error.
      Decoded<Message> m = decodeMessage(f);
      if (!m.ok()) {
        EXPECT_TRUE(m.error().code == ErrorCode::kBadPayload ||
                    m.error().code == ErrorCode::kUnknownType);
      }
    }
  }
}

TEST(LinkFrameDecoder, LargeFramesAcrossCompaction) {
  FrameDecoder decoder;
  std::vector<std::uint32_t> seqs;
  Bytes stream;
  for (std::uint32_t i = 0; i < 12; ++i) {
    append(stream, test::sampleTelemetry(i * 4000, 4000).encode(i));
  }
  for (std::size_t pos = 0; pos < stream.size(); pos += 50000) {
    decoder.feed(ByteView(stream).subspan(pos, std::min<std::size_t>(50000, stream.size() - pos)));
    for (const Frame& f : framesOf(drain(decoder))) seqs.push_back(f.sequence);
    EXPECT_LE(decoder.bufferedBytes(), kMaxFrameSize + 50000);
  }
  ASSERT_EQ(seqs.size(), 12u);
  for (std::uint32_t i = 0; i < 12; ++i) EXPECT_EQ(seqs[i], i);
}

}  // namespace
}  // namespace fivebar::link
