#pragma once
// Constants and message types of the controller link, protocol version 1
// (docs/link-protocol.md is the specification; every number here is defined there).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace fivebar::link {

/// First four bytes of every frame: 'F' 'B' 'L' 'K'.
inline constexpr std::array<std::uint8_t, 4> kMagic{0x46, 0x42, 0x4C, 0x4B};
inline constexpr std::uint8_t kProtocolVersion = 1;
/// Minor version of this implementation (1.1: roles, CONTROL and CONTROL_STATE; 1.2: the
/// trailing telemetry column `sdot`). HELLO and WELCOME carry it as `protocol_minor`; a peer
/// without it speaks 1.0.
inline constexpr std::uint16_t kProtocolMinor = 2;
/// magic(4) version(1) type(1) flags(2) sequence(4) payload_length(4) crc32(4).
inline constexpr std::size_t kHeaderSize = 20;
/// Largest frame, header included.
inline constexpr std::size_t kMaxFrameSize = std::size_t{1} << 20;
inline constexpr std::size_t kMaxPayloadSize = kMaxFrameSize - kHeaderSize;
/// request_seq of a reply that answers no request (an unsolicited STATE, PARAMS or ERROR).
inline constexpr std::uint32_t kNoRequest = 0xFFFFFFFFu;
inline constexpr std::uint16_t kDefaultPort = 47115;
inline constexpr std::uint32_t kDefaultHeartbeatPeriodMs = 100;
inline constexpr std::uint32_t kDefaultWatchdogTimeoutMs = 500;
inline constexpr std::uint32_t kHandshakeTimeoutMs = 5000;
/// Nonces and MACs of the challenge-response authentication.
inline constexpr std::size_t kNonceSize = 32;
inline constexpr std::size_t kMacSize = 32;
using Nonce = std::array<std::uint8_t, kNonceSize>;
using Mac = std::array<std::uint8_t, kMacSize>;

/// Message type numbers (header byte 5).
enum class MessageType : std::uint8_t {
  // Session.
  kHello = 0x01,
  kAuthChallenge = 0x02,
  kAuthResponse = 0x03,
  kWelcome = 0x04,
  kHeartbeat = 0x05,
  kBye = 0x06,
  kError = 0x07,
  // Parameter sets.
  kSetParams = 0x10,
  kParamsAccepted = 0x11,
  kParamsRejected = 0x12,
  kGetParams = 0x13,
  kParams = 0x14,
  // Controller state.
  kArm = 0x20,
  kDisarm = 0x21,
  kStart = 0x22,
  kStop = 0x23,
  kResetFault = 0x24,
  kGetState = 0x25,
  kState = 0x26,
  // Roles (protocol 1.1).
  kControl = 0x27,
  kControlState = 0x28,
  // Telemetry.
  kSubscribe = 0x30,
  kSubscribed = 0x31,
  kUnsubscribe = 0x32,
  kTelemetry = 0x33,
};

enum class Direction { kClientToServer, kServerToClient, kBoth };

/// The message type of a header's type byte; nullopt for a number version 1 does not define.
std::optional<MessageType> toMessageType(std::uint8_t raw);
/// "HELLO", "SET_PARAMS", ... as in the specification.
std::string_view messageTypeName(MessageType type);
/// Who may send a message of this type.
Direction messageDirection(MessageType type);
/// True for the types that may be exchanged before WELCOME (HELLO, AUTH_*, WELCOME, ERROR, BYE).
bool allowedDuringHandshake(MessageType type);

}  // namespace fivebar::link
