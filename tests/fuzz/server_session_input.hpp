#pragma once
// Layout of a fuzz input for server_session_fuzz (shared with its corpus writer):
//   byte 0: bit 0 a shared secret is configured; bits 1..2 + 1 = the connection limit (1..4).
//   then steps of [u8 op][u8 arg][u16 length, little-endian][length bytes] (the length is cut
//   to what remains). op % 8:
//     0 accept a connection            1 bytes for session arg % 8 (raw, any content)
//     2 time advances by `length` ms, then tick (no bytes follow this step)
//     3 the transport of session arg % 8 closes
//     4 answer the oldest event (arg: how: accept, reject, fail, refuse)
//     5 the controller's state becomes arg % 5
//     6 one telemetry row
//     7 a valid message for session arg % 8, chosen by the first byte (a correct MAC when the
//       second byte is odd and a challenge was seen)

#include <cstdint>

#include "core/common/bytes.hpp"

namespace fivebar::link::fuzz {

enum class SessionOp : std::uint8_t {
  kAccept = 0,
  kBytes = 1,
  kTime = 2,
  kClose = 3,
  kAnswer = 4,
  kState = 5,
  kTelemetry = 6,
  kMessage = 7,
};

/// Message choices of kMessage (first byte % kMessageKinds).
enum class SessionMessage : std::uint8_t {
  kHello = 0,
  kHelloOld,
  kAuthResponse,
  kHeartbeat,
  kTake,
  kRelease,
  kArm,
  kStart,
  kStop,
  kDisarm,
  kSetParams,
  kGetState,
  kGetParams,
  kSubscribe,
  kUnsubscribe,
  kBye,
  kError,
  kCount,
};

inline void appendStep(Bytes& out, SessionOp op, std::uint8_t arg, const Bytes& body = {}) {
  out.push_back(static_cast<std::uint8_t>(op));
  out.push_back(arg);
  out.push_back(static_cast<std::uint8_t>(body.size() & 0xFF));
  out.push_back(static_cast<std::uint8_t>((body.size() >> 8) & 0xFF));
  out.insert(out.end(), body.begin(), body.end());
}

inline void appendMessage(Bytes& out, std::uint8_t session, SessionMessage m,
                          std::uint8_t extra = 1) {
  appendStep(out, SessionOp::kMessage, session, Bytes{static_cast<std::uint8_t>(m), extra});
}

inline void appendTime(Bytes& out, std::uint16_t ms) {
  out.push_back(static_cast<std::uint8_t>(SessionOp::kTime));
  out.push_back(0);
  out.push_back(static_cast<std::uint8_t>(ms & 0xFF));
  out.push_back(static_cast<std::uint8_t>(ms >> 8));
}

}  // namespace fivebar::link::fuzz
