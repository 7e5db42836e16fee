#pragma once
// The client's end of a link session (docs/link-protocol.md), sans I/O: it takes the bytes the
// socket gave and the time, and returns the bytes to send and what happened (events), as
// FrameDecoder does for frames. No sockets, threads or clocks inside: the caller (the studio's
// ControllerLink, or a test with a scripted server) owns the transport and the time.
//
// What it does: the handshake (HELLO with protocol_minor 1; AUTH_RESPONSE with the secret's
// MAC and the check of the server's proof), heartbeats both ways and the watchdog, requests
// in flight with their time limits, round-trip statistics from a GET_STATE every second, the
// telemetry subscription and its gap counting, uploads confirmed by PARAMS_ACCEPTED's hash and
// a GET_PARAMS read-back, the state commands and the CONTROL take/release of protocol 1.1
// (an ARM, START, RESET_FAULT or upload from an observer takes control first; STOP and DISARM
// never need it).

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/link/byte_io.hpp"
#include "core/link/error_budget.hpp"
#include "core/link/frame_decoder.hpp"
#include "core/link/message.hpp"
#include "core/link/telemetry_gap.hpp"

namespace fivebar::link {

struct ClientConfig {
  std::string clientName = "fivebar-studio 0.1.0";
  /// Shared secret, raw bytes; empty: no authentication (a server asking for one is left).
  std::string secret;
  /// Proposed heartbeat period and watchdog timeout (WELCOME says what is in force).
  std::uint32_t heartbeatPeriodMs = kDefaultHeartbeatPeriodMs;
  std::uint32_t watchdogTimeoutMs = kDefaultWatchdogTimeoutMs;
  /// Telemetry decimation subscribed after WELCOME; 0: none.
  std::uint16_t decimation = 4;
  /// The minor protocol version sent in HELLO (1: roles, CONTROL; 2: the telemetry column
  /// `sdot`).
  std::uint16_t protocolMinor = kProtocolMinor;
};

/// Why a configuration cannot be used, before anything is sent (a secret under 16 bytes, an
/// empty client name), naming the field and the bound; nullopt if it can.
std::optional<std::string> checkClientConfig(const ClientConfig& config);

/// The outcome of an upload.
struct UploadOutcome {
  bool ok = false;
  /// "in force from cycle 123456, hash 9f2c…, read back identical", or why not.
  std::string message;
  /// PARAMS_REJECTED's violations (empty otherwise).
  std::vector<ParamViolation> violations;
  std::string hash;
  std::uint64_t appliedCycle = 0;
};

namespace client_event {
/// WELCOME accepted (and the server's proof checked): the session is established.
struct Established {
  Welcome welcome;
};
/// The session is over: send what takeOutput() holds, then close the connection. `final`:
/// do not reconnect (the secret or the protocol version was refused).
struct Closed {
  std::string why;
  bool final = false;
};
/// A STATE came (an answer, a report or an unsolicited change).
struct StateChanged {
  State state;
};
/// A PARAMS came: the controller's set is known (or changed).
struct ParamsChanged {
  Params params;
  /// sha256(json) equals the hash the server sent with it.
  bool selfConsistent = true;
};
struct UploadFinished {
  UploadOutcome outcome;
};
/// A state command was refused (ERROR COMMAND_REFUSED answering it).
struct CommandRefused {
  MessageType command = MessageType::kArm;
  std::string text;
};
struct TelemetryRows {
  Telemetry frame;
  /// The frame did not start at the row that was due.
  std::optional<TelemetryGap> gap;
};
/// SUBSCRIBED: the decimation in force (0: not subscribed); the row counters restarted.
struct Subscribed {
  std::uint16_t decimation = 0;
  /// The counters of the subscription that ended here.
  std::uint64_t rowsReceivedBefore = 0;
  std::uint64_t rowsLostBefore = 0;
};
/// This session's role or the holder changed (a CONTROL answered, or another session took or
/// released control).
struct RoleChanged {
  ControlState state;
};
/// A CONTROL was refused (ERROR COMMAND_REFUSED answering it): the server's text, such as
/// "CONTROL refused: session 2 (fivebar-studio 0.1.0) holds control".
struct ControlRefused {
  ControlAction action = ControlAction::kTake;
  std::string text;
};
/// A line for a log: errors of the controller, refusals, protocol errors.
struct Log {
  std::string text;
  bool error = false;
};
}  // namespace client_event

using ClientEvent =
    std::variant<client_event::Established, client_event::Closed, client_event::StateChanged,
                 client_event::ParamsChanged, client_event::UploadFinished,
                 client_event::CommandRefused, client_event::TelemetryRows,
                 client_event::Subscribed, client_event::RoleChanged, client_event::ControlRefused,
                 client_event::Log>;

class ClientSession {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;

  enum class Phase { kNotStarted, kHandshake, kEstablished, kClosed };

  /// Answers not in within this time make the link count as failed (section 5: 2 s).
  static constexpr std::chrono::milliseconds kRequestTimeout{2000};
  /// An upload's validation and its switch at a cycle boundary.
  static constexpr std::chrono::milliseconds kUploadTimeout{5000};
  static constexpr std::chrono::milliseconds kHandshakeTimeout{kHandshakeTimeoutMs};
  static constexpr std::chrono::milliseconds kProbePeriod{1000};
  static constexpr std::size_t kRttWindow = 20;

  /// Precondition: checkClientConfig(config) is nullopt (else the first start() closes the
  /// session with that reason). `clientNonce`: the nonce of AUTH_RESPONSE (tests fix it).
  explicit ClientSession(ClientConfig config, std::optional<Nonce> clientNonce = std::nullopt);

  /// The transport is connected: sends HELLO.
  void start(TimePoint now);
  /// Bytes received from the server.
  void receive(ByteView bytes, TimePoint now);
  void receive(std::string_view bytes, TimePoint now);
  /// Time passes: heartbeats, the watchdog, the handshake and request time limits, the RTT
  /// probe. Call it often (every 20 ms or so).
  void tick(TimePoint now);
  /// The transport closed under us (the peer closed, a socket error).
  void transportClosed(std::string_view why);
  /// Ends the session from this side: BYE (if the handshake was reached), then close.
  void close(std::string_view text);

  // ---- requests; each returns false with lastRefusal() when it cannot be sent now
  /// Uploads one JSON object (SET_PARAMS), then confirms it by PARAMS_ACCEPTED's hash and a
  /// GET_PARAMS read-back; UploadFinished tells.
  bool upload(std::string json, TimePoint now);
  bool uploading() const { return uploadSeq_.has_value() || verifySeq_.has_value(); }
  bool requestParams(TimePoint now);
  /// ARM, START, STOP, DISARM or RESET_FAULT.
  bool command(MessageType command, TimePoint now);
  /// SUBSCRIBE with this decimation (0: UNSUBSCRIBE).
  bool subscribe(std::uint16_t decimation, TimePoint now);
  /// CONTROL take / release (protocol 1.1; refused when the server speaks 1.0).
  bool takeControl(TimePoint now);
  bool releaseControl(TimePoint now);
  const std::string& lastRefusal() const { return refusal_; }

  // ---- output
  /// The bytes to write to the socket, in order (empties the buffer).
  Bytes takeOutput();
  bool hasOutput() const { return !out_.empty(); }
  std::vector<ClientEvent> takeEvents();

  // ---- what is known
  Phase phase() const { return phase_; }
  const ClientConfig& config() const { return config_; }
  const std::optional<Welcome>& welcome() const { return welcome_; }
  std::optional<ControllerState> controllerState() const { return state_; }
  /// The reason and cycle of the latest change seen (nullopt after a change missed).
  std::optional<StateReason> controllerReason() const { return reason_; }
  std::uint64_t stateCycle() const { return stateCycle_; }
  /// Protocol 1.1 roles: the server knows them (WELCOME protocol_minor >= 1 and the
  /// "control" capability).
  bool rolesSupported() const { return rolesSupported_; }
  bool inControl() const { return role_ == SessionRole::kController; }
  /// Whether some session holds control and which (0: not known). Learnt from CONTROL_STATE,
  /// or from the text of a refused CONTROL ("session 2 ... holds control").
  bool controlHeld() const { return held_; }
  std::uint32_t holderSessionId() const { return holder_; }
  /// WELCOME's session_id (0 from a 1.0 server).
  std::uint32_t sessionId() const { return welcome_ ? welcome_->sessionId : 0; }
  const std::string& controllerParamsJson() const { return ctlJson_; }
  const std::string& controllerParamsHash() const { return ctlHash_; }

  /// Round trips of the GET_STATE probes (ms): the latest, and over the last 20; NaN before
  /// the first answer.
  double rttLastMs() const;
  double rttMinMs() const;
  double rttMedianMs() const;
  double rttMaxMs() const;
  std::size_t rttSamples() const { return rtts_.size(); }

  /// Telemetry of the current subscription (counters restart with each SUBSCRIBED).
  const TelemetryGapDetector& telemetry() const { return gap_; }
  std::uint16_t decimationInForce() const { return decimation_; }
  /// Errors of section 4 counted against the budget within its window.
  std::size_t recentErrors() const { return budget_.recent(); }
  std::size_t requestsInFlight() const { return pending_.size(); }

 private:
  struct Pending {
    MessageType type;
    TimePoint sent;
    std::chrono::milliseconds timeout;
    /// The CONTROL take sent just before this request (an observer's ARM, START, upload).
    std::optional<std::uint32_t> takeSeq = std::nullopt;
    ControlAction action = ControlAction::kTake;
  };

  std::uint32_t send(const Message& m);
  std::uint32_t sendTracked(const Message& m, MessageType type, TimePoint now,
                            std::chrono::milliseconds timeout = kRequestTimeout);
  void sendError(ErrorCode code, bool fatal, std::uint32_t requestSeq, const std::string& text);
  void emitLog(std::string text, bool error);
  void lose(std::string why, bool final = false);
  bool refuse(std::string why);
  bool established() const { return phase_ == Phase::kEstablished; }

  void onFrameError(const FrameError& e, std::uint32_t requestSeq, TimePoint now);
  void handleHandshake(Message& m, TimePoint now);
  void onWelcome(const Welcome& w, TimePoint now);
  void handle(Message& m, std::uint32_t seq, TimePoint now);
  void onState(const State& s, TimePoint now);
  void onParamsAccepted(const ParamsAccepted& a, TimePoint now);
  void onParamsRejected(const ParamsRejected& r);
  void onParams(Params p);
  void onError(const ErrorMessage& e);
  void finishUpload(UploadOutcome outcome);
  void sendHeartbeat(TimePoint now);
  /// Takes control first if this request needs it and this session is an observer; the seq of
  /// the CONTROL sent, if any.
  std::optional<std::uint32_t> takeFirst(TimePoint now);
  void onControlState(const ControlState& c);
  std::string refusalText(const Pending& pd, const ErrorMessage& e) const;

  ClientConfig config_;
  Nonce clientNonce_{};
  Nonce serverNonce_{};
  bool challenged_ = false;
  Phase phase_ = Phase::kNotStarted;
  std::string refusal_;

  FrameDecoder decoder_;
  ErrorBudget budget_;
  std::uint32_t txSeq_ = 0;
  Bytes out_;
  std::vector<ClientEvent> events_;

  TimePoint phaseStart_{};
  TimePoint lastRx_{};
  TimePoint nextHeartbeat_{};
  TimePoint nextProbe_{};
  std::uint64_t peerSentNs_ = 0;

  std::optional<Welcome> welcome_;
  std::optional<ControllerState> state_;
  std::optional<StateReason> reason_;
  std::uint64_t stateCycle_ = 0;

  std::map<std::uint32_t, Pending> pending_;
  std::optional<std::uint32_t> probeSeq_;
  std::deque<double> rtts_;

  std::optional<std::uint32_t> uploadSeq_, verifySeq_;
  std::string uploadJson_, uploadHash_;
  UploadOutcome uploadOutcome_;
  std::string ctlJson_, ctlHash_;

  std::uint16_t decimation_ = 0;
  TelemetryGapDetector gap_;

  bool rolesSupported_ = false;
  SessionRole role_ = SessionRole::kObserver;
  bool held_ = false;
  std::uint32_t holder_ = 0;
  std::optional<std::uint32_t> takeInFlight_;
  /// Refusal texts of CONTROL requests, by their seq (the few latest).
  std::map<std::uint32_t, std::string> controlRefusals_;
};

}  // namespace fivebar::link
