#pragma once
// Session messages: handshake (HELLO, AUTH_CHALLENGE, AUTH_RESPONSE, WELCOME), HEARTBEAT, BYE
// and ERROR. Every message struct has the same interface:
//   check()          the problem a receiver would report (BAD_PAYLOAD), or nullopt
//   encodePayload()  the payload bytes; throws std::invalid_argument if check() fails
//   encode(seq)      the whole frame
//   decodePayload()  / decode(frame): never throw; BAD_PAYLOAD / UNEXPECTED_MESSAGE errors

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/link/byte_io.hpp"
#include "core/link/controller_state.hpp"
#include "core/link/decoded.hpp"
#include "core/link/error_code.hpp"
#include "core/link/frame.hpp"
#include "core/link/protocol.hpp"
#include "core/link/role_messages.hpp"

namespace fivebar::link {

inline constexpr std::size_t kMaxNameBytes = 128;
inline constexpr std::size_t kMaxByeTextBytes = 1024;
inline constexpr std::size_t kMaxErrorTextBytes = 4096;
inline constexpr std::size_t kMaxTraceColumns = 256;
inline constexpr std::uint32_t kMaxHeartbeatMs = 60000;
/// Smallest max_frame_size a server may announce.
inline constexpr std::size_t kMinAnnouncedFrameSize = 1024;

/// 0x01, client -> server, JSON.
struct Hello {
  static constexpr MessageType kType = MessageType::kHello;
  std::uint16_t protocolVersion = kProtocolVersion;
  std::string clientName;
  /// Proposed heartbeat period and watchdog timeout; WELCOME says what is in force.
  std::uint32_t heartbeatPeriodMs = kDefaultHeartbeatPeriodMs;
  std::uint32_t watchdogTimeoutMs = kDefaultWatchdogTimeoutMs;
  /// Minor version the client speaks (1: roles); 0 when `protocol_minor` is absent (a 1.0
  /// client). Sent only when above 0.
  std::uint16_t protocolMinor = 0;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<Hello> decodePayload(ByteView payload);
  static Decoded<Hello> decode(const Frame& frame);
  bool operator==(const Hello&) const = default;
};

/// Authentication algorithms (AUTH_CHALLENGE byte 0).
enum class AuthAlgorithm : std::uint8_t { kHmacSha256 = 1 };

/// 0x02, server -> client, binary: u8 algorithm, u8[3] reserved, u8[32] server_nonce.
struct AuthChallenge {
  static constexpr MessageType kType = MessageType::kAuthChallenge;
  AuthAlgorithm algorithm = AuthAlgorithm::kHmacSha256;
  Nonce serverNonce{};

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<AuthChallenge> decodePayload(ByteView payload);
  static Decoded<AuthChallenge> decode(const Frame& frame);
  bool operator==(const AuthChallenge&) const = default;
};

/// 0x03, client -> server, binary: u8[32] client_nonce, u8[32] mac.
struct AuthResponse {
  static constexpr MessageType kType = MessageType::kAuthResponse;
  Nonce clientNonce{};
  Mac mac{};

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<AuthResponse> decodePayload(ByteView payload);
  static Decoded<AuthResponse> decode(const Frame& frame);
  bool operator==(const AuthResponse&) const = default;
};

struct RobotIdentity {
  std::string id;     ///< Unique name of the robot or simulator instance.
  std::string model;  ///< Kinematic model ("five-bar parallel, RR-RR").
  std::string plant;  ///< "simulated" or "hardware".

  bool operator==(const RobotIdentity&) const = default;
};

/// 0x04, server -> client, JSON.
struct Welcome {
  static constexpr MessageType kType = MessageType::kWelcome;
  std::uint16_t protocolVersion = kProtocolVersion;
  std::string serverName;
  RobotIdentity robot;
  /// Quantity -> unit ("length" -> "m", ...).
  std::map<std::string, std::string> units;
  std::vector<std::string> capabilities;
  /// Controller sample time Ts in seconds (0.00025 at 4 kHz).
  double sampleTime = 0.0;
  std::vector<std::string> traceColumns;
  /// Unit of each trace column, same length as traceColumns ("1" for dimensionless).
  std::vector<std::string> traceUnits;
  std::uint32_t heartbeatPeriodMs = kDefaultHeartbeatPeriodMs;
  std::uint32_t watchdogTimeoutMs = kDefaultWatchdogTimeoutMs;
  std::uint32_t maxFrameSize = static_cast<std::uint32_t>(kMaxFrameSize);
  ControllerState state = ControllerState::kIdle;
  /// Hash of the active parameter set.
  std::string paramsHash;
  /// HMAC proof of the server, present exactly when the session was authenticated.
  std::optional<Mac> serverProof;
  /// Protocol 1.1: the minor in force (min of the client's and the server's). When it is 0,
  /// the three fields below are not sent and must keep their defaults; when it is 1 or more
  /// they are all sent (session_id >= 1, max_sessions >= 1).
  std::uint16_t protocolMinor = 0;
  /// The server's number of this session (1, 2, ... in accept order).
  std::uint32_t sessionId = 0;
  /// The role the session starts with (every session starts as an observer).
  SessionRole role = SessionRole::kObserver;
  /// The server's connection limit.
  std::uint32_t maxSessions = 0;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<Welcome> decodePayload(ByteView payload);
  static Decoded<Welcome> decode(const Frame& frame);
  bool operator==(const Welcome&) const = default;
};

/// 0x05, both ways, binary: u64 sent_ns, u64 echo_ns.
struct Heartbeat {
  static constexpr MessageType kType = MessageType::kHeartbeat;
  /// Sender's monotonic clock at sending, nanoseconds.
  std::uint64_t sentNs = 0;
  /// sent_ns of the latest HEARTBEAT received from the peer (0 before the first).
  std::uint64_t echoNs = 0;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<Heartbeat> decodePayload(ByteView payload);
  static Decoded<Heartbeat> decode(const Frame& frame);
  bool operator==(const Heartbeat&) const = default;
};

enum class ByeReason : std::uint16_t { kNormal = 0, kShuttingDown = 1, kRestarting = 2 };

/// 0x06, both ways, binary: u16 reason, u16 reserved, UTF-8 text (0..1024 bytes) to the end.
struct Bye {
  static constexpr MessageType kType = MessageType::kBye;
  /// Raw value: receivers treat numbers they do not know as kNormal.
  ByeReason reason = ByeReason::kNormal;
  std::string text;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<Bye> decodePayload(ByteView payload);
  static Decoded<Bye> decode(const Frame& frame);
  bool operator==(const Bye&) const = default;
};

/// 0x07, both ways, binary: u16 code, u8 fatal (0|1), u8 reserved, u32 request_seq,
/// UTF-8 text (0..4096 bytes) to the end. Layout frozen for all protocol versions.
struct ErrorMessage {
  static constexpr MessageType kType = MessageType::kError;
  /// Raw value: codes a receiver does not know are kept as they came.
  ErrorCode code = ErrorCode::kInternal;
  /// The sender closes the connection after this frame.
  bool fatal = false;
  /// Sequence number of the frame this error answers, or kNoRequest.
  std::uint32_t requestSeq = kNoRequest;
  std::string text;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<ErrorMessage> decodePayload(ByteView payload);
  static Decoded<ErrorMessage> decode(const Frame& frame);
  bool operator==(const ErrorMessage&) const = default;
};

}  // namespace fivebar::link
