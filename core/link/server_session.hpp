#pragma once
// The server side of the controller link without I/O (docs/link-protocol.md): bytes and time go
// in, frames and events come out, as with FrameDecoder. No sockets, no threads, no clock: the
// caller (app/controller/server.cpp, the tests, the fuzz target) passes `now` to every call.
//
// Two classes:
//  - ServerSession: one connection. Phases, the handshake and the shared secret's
//    challenge-response (a failed authentication is answered 1 s of input time later), the
//    heartbeats and the watchdog, the error budget (core/link/error_budget), the order of
//    requests (one request that needs the caller is outstanding at a time; later requests wait
//    in a bounded queue, heartbeats are handled at once), the telemetry subscription, and the
//    output buffer the caller writes to its socket.
//  - ServerCore: every session of a server and what they share: the connection limit, the
//    session that holds control (roles, protocol 1.1), the controller's state and active set
//    as the caller last reported them, and the events for the caller.
//
// Events (ServerEvent) ask the caller to act: a state command for the control loop, an upload to
// validate off the network thread (the caller answers with uploadAccepted / uploadRejected /
// uploadFailed), the loss of the controlling session (safe_hold), log lines. Every text sent is
// made valid UTF-8 and bounded first; an exception inside a session ends that session only,
// with ERROR(INTERNAL, fatal).

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/link/error_budget.hpp"
#include "core/link/frame_decoder.hpp"
#include "core/link/heartbeat_negotiation.hpp"
#include "core/link/message.hpp"

namespace fivebar::link {

using SessionClock = std::chrono::steady_clock;
using SessionTime = SessionClock::time_point;
using SessionId = std::uint32_t;

/// What the server announces and the bounds it keeps; fixed for the process.
struct ServerConfig {
  std::string serverName = "fivebar-controller 0.1.0";
  RobotIdentity robot{"fivebar-sim-01", "five-bar parallel, RR-RR", "simulated"};
  std::map<std::string, std::string> units{
      {"length", "m"}, {"angle", "rad"}, {"time", "s"}, {"torque", "N*m"}};
  std::vector<std::string> capabilities{"params", "telemetry", "arm", "control"};
  /// The controller's Ts (WELCOME sample_time_s; telemetry frame sizes).
  double sampleTime = 0.00025;
  std::vector<std::string> traceColumns;  ///< default: kTraceColumns
  std::vector<std::string> traceUnits;    ///< one per column
  /// How many of the leading traceColumns a session below minor version 2 (kSdotMinor) gets, in
  /// WELCOME, SUBSCRIBED and TELEMETRY (0: all of them). Default: kTraceColumnsV1.
  std::size_t legacyColumns = 0;
  /// Set: every client must authenticate (section 6.3).
  std::optional<Bytes> secret;
  /// Connection limit (--max-sessions): the connection above it is answered ERROR(BUSY).
  std::uint32_t maxSessions = 8;
  /// Connections above the limit that may wait at once for their BUSY answer; further ones are
  /// closed at accept (ServerCore::accept returns nullopt).
  std::uint32_t maxRefusing = 16;
  std::chrono::milliseconds authFailureDelay{1000};
  /// How long a connection above the limit may take to send HELLO before it gets BUSY anyway.
  std::chrono::milliseconds busyDeadline{1000};
  /// How long the control loop may take to answer a state command.
  std::chrono::milliseconds commandDeadline{1000};
  /// How long the caller may take to give an upload's verdict (its own budget is smaller).
  std::chrono::milliseconds uploadDeadline{10000};
  /// Requests that wait behind an outstanding one; with a full queue the session reads no more
  /// (wantsInput() is false) until the outstanding request is answered.
  std::size_t maxQueuedRequests = 32;
  /// Unsent output above which telemetry frames are dropped (visible as a row gap).
  std::size_t maxTelemetryBacklog = std::size_t{16} << 20;
  /// Unsent output above which the session is dropped (a client that does not read).
  std::size_t maxOutputBacklog = std::size_t{32} << 20;
  /// How long a closing session may take to have its last frames written.
  std::chrono::milliseconds closingDeadline{2000};

  /// The configuration of fivebar-controller with the engine's trace columns.
  static ServerConfig withEngineColumns();
};

/// The controller as the caller last reported it (ServerCore::setController/setActiveParams).
struct ControllerView {
  ControllerState state = ControllerState::kIdle;
  std::uint64_t cycle = 0;
  std::string paramsHash = std::string(64, '0');
  std::string paramsJson = "{}";
};

enum class SessionPhase : std::uint8_t {
  kHandshake,       ///< accepted, waiting for HELLO
  kAuthenticating,  ///< AUTH_CHALLENGE sent, waiting for AUTH_RESPONSE
  kAuthFailing,     ///< wrong MAC: AUTH_FAILED is due 1 s later; input is ignored
  kEstablished,     ///< WELCOME sent
  kClosing,         ///< last frames queued (fatal ERROR, BYE): close once the output is written
  kClosed,          ///< the transport is gone
};
std::string_view sessionPhaseName(SessionPhase phase);
/// The phase changes a session makes (the fuzz target checks them).
bool legalPhaseChange(SessionPhase from, SessionPhase to);

namespace server_event {
/// ARM, DISARM, START, STOP or RESET_FAULT for the control loop; answer with
/// ServerCore::stateChanged (the STATE of the command) or commandRefused.
struct Command {
  SessionId session = 0;
  std::uint32_t requestSeq = 0;
  MessageType command = MessageType::kArm;
};
/// A SET_PARAMS from the controlling session, its payload as it came (not parsed on the network
/// thread): parse and validate it off the network thread, then answer with uploadAccepted,
/// uploadRejected, uploadBadPayload (not a strict JSON object) or uploadFailed.
struct Upload {
  SessionId session = 0;
  std::uint32_t requestSeq = 0;
  std::string json;
};
/// The controlling session is gone (BYE, watchdog, connection loss): armed or running, the
/// controller goes to safe_hold with this reason.
struct ControlLost {
  SessionId session = 0;
  StateReason reason = StateReason::kConnectionLost;
};
/// A session subscribed to telemetry.
struct Subscribed {
  SessionId session = 0;
  std::uint16_t decimation = 0;
};
/// A line for the server's log (valid UTF-8).
struct Log {
  SessionId session = 0;
  std::string text;
};
}  // namespace server_event

using ServerEvent =
    std::variant<server_event::Command, server_event::Upload, server_event::ControlLost,
                 server_event::Subscribed, server_event::Log>;

/// A violation made fit for PARAMS_REJECTED: texts valid UTF-8 within 1024 bytes, a message
/// that is not empty, a value that is compact JSON (else the value's text as a JSON string).
ParamViolation sanitizedViolation(ParamViolation v);

class ServerCore;

class ServerSession {
 public:
  ServerSession(ServerCore& core, SessionId id, SessionTime now, bool overLimit);

  SessionId id() const { return id_; }
  SessionPhase phase() const { return phase_; }
  SessionRole role() const;
  /// protocol_minor in force (0 until WELCOME, and for a 1.0 client).
  std::uint16_t minor() const { return minor_; }
  /// The trace columns this session gets (the leading ones of the server's; section 10).
  std::size_t columns() const;
  const std::string& clientName() const { return name_; }
  /// Name for messages: "session 2 (fivebar-studio 0.1.0)".
  std::string label() const;
  std::uint16_t decimation() const { return decimation_; }
  std::size_t queuedRequests() const { return queue_.size(); }
  bool hasOutstandingRequest() const { return outstanding_.has_value(); }
  std::size_t recentErrors() const { return budget_.recent(); }
  const HeartbeatTiming& timing() const { return timing_; }

  /// Bytes to write to the transport, and how many were written.
  ByteView output() const;
  void consumeOutput(std::size_t n);
  /// False while the request queue is full or the session is closing: read nothing then.
  bool wantsInput() const;
  /// Closing with nothing left to write, or closed: the caller closes the transport.
  bool finished() const;
  /// The earliest time at which tick() has something to do (for the caller's poll timeout).
  std::optional<SessionTime> nextDeadline() const;

 private:
  friend class ServerCore;
  struct Outstanding {
    MessageType type = MessageType::kArm;
    std::uint32_t seq = 0;
    SessionTime deadline{};
  };
  struct QueuedRequest {
    std::uint32_t seq = 0;
    Message message;
  };

  void receive(ByteView bytes, SessionTime now);
  void transportClosed(SessionTime now);
  void tick(SessionTime now);
  void pump(SessionTime now);
  void onFrame(const Frame& frame, SessionTime now);
  void onHandshake(std::uint32_t seq, const Message& m, SessionTime now);
  void request(std::uint32_t seq, const Message& m, SessionTime now);
  void control(std::uint32_t seq, const Control& c);
  void subscribe(std::uint32_t seq, const Subscribe& s);
  void drainQueue(SessionTime now);
  void answered(SessionTime now);
  void welcome(const std::optional<Mac>& proof);
  void protocolError(ErrorCode code, const std::string& text, std::uint32_t seq, SessionTime now);
  void refuse(std::uint32_t seq, const std::string& text);
  void fail(ErrorCode code, std::uint32_t seq, const std::string& text);
  void close(std::optional<StateReason> lost);
  void send(const Message& m);
  void setPhase(SessionPhase to);
  void telemetryRow(std::uint64_t cycle, std::span<const double> values, SessionTime now);
  void flushTelemetry();
  void controlStateChanged();

  ServerCore& core_;
  SessionId id_;
  SessionPhase phase_ = SessionPhase::kHandshake;
  bool overLimit_ = false;
  FrameDecoder decoder_;
  Bytes out_;
  std::size_t outPos_ = 0;
  std::uint32_t outSeq_ = 0;
  std::string name_;
  std::uint16_t minor_ = 0;
  Nonce serverNonce_{};
  HeartbeatTiming timing_{kDefaultHeartbeatPeriodMs, kDefaultWatchdogTimeoutMs};
  SessionTime acceptedAt_{};
  SessionTime lastRx_{};
  std::optional<SessionTime> lastHeartbeat_;
  SessionTime authFailAt_{};
  SessionTime closingAt_{};
  std::uint32_t authFailSeq_ = kNoRequest;
  std::uint64_t peerSentNs_ = 0;
  ErrorBudget budget_;
  std::optional<Outstanding> outstanding_;
  std::deque<QueuedRequest> queue_;
  // Telemetry subscription.
  std::uint16_t decimation_ = 0;
  std::uint16_t rowsPerFrame_ = 0;
  std::uint64_t firstCycle_ = 0;
  std::uint64_t pendingFirst_ = 0;
  std::uint16_t pendingRows_ = 0;
  SessionTime pendingSince_{};
  std::vector<double> pending_;
};

class ServerCore {
 public:
  explicit ServerCore(ServerConfig config);
  ServerCore(const ServerCore&) = delete;
  ServerCore& operator=(const ServerCore&) = delete;

  const ServerConfig& config() const { return config_; }

  /// A new connection: its session id (1, 2, ... in accept order), or nullopt when even the
  /// connections waiting for their BUSY answer are at their bound (close it at once).
  std::optional<SessionId> accept(SessionTime now);
  /// Bytes read from the session's transport.
  void receive(SessionId id, ByteView bytes, SessionTime now);
  /// The session's transport closed (or failed); the session is closed.
  void transportClosed(SessionId id, SessionTime now);
  /// Timers of every session: handshake timeout, watchdog, heartbeats, the delayed
  /// AUTH_FAILED, BUSY deadlines, answers overdue, telemetry not yet sent.
  void tick(SessionTime now);
  /// Forgets a finished session (after the caller closed its transport).
  void remove(SessionId id);

  /// The controller's state and cycle now (call before receive, for GET_STATE and WELCOME).
  void setController(ControllerState state, std::uint64_t cycle);
  /// The active set (canonical JSON text and its hash).
  void setActiveParams(std::string hash, std::string json);
  const ControllerView& controller() const { return view_; }

  /// A state change of the controller: the answer to `session`'s command `st.requestSeq`, or
  /// unsolicited (session 0). Every other established session gets it unsolicited.
  void stateChanged(const State& st, SessionId session);
  /// The control loop refused `session`'s command: ERROR(COMMAND_REFUSED).
  void commandRefused(SessionId session, std::uint32_t requestSeq, std::string_view text);
  /// The upload is in force (PARAMS_ACCEPTED; the other sessions get PARAMS unsolicited).
  void uploadAccepted(SessionId session, std::uint32_t requestSeq, std::uint64_t appliedCycle,
                      const std::string& hash, const std::string& json);
  void uploadRejected(SessionId session, std::uint32_t requestSeq,
                      std::vector<ParamViolation> violations);
  /// The payload is not a strict JSON object (spec 8.1): ERROR(BAD_PAYLOAD), non-fatal, counted
  /// in the error budget like any malformed payload.
  void uploadBadPayload(SessionId session, std::uint32_t requestSeq, std::string_view text);
  /// The upload could not be judged (ERROR(INTERNAL), non-fatal).
  void uploadFailed(SessionId session, std::uint32_t requestSeq, std::string_view text);
  /// One telemetry row (the engine's trace columns) of controller cycle `cycle`.
  void telemetryRow(std::uint64_t cycle, std::span<const double> values, SessionTime now);

  std::optional<ServerEvent> nextEvent();
  /// nullptr for an unknown id.
  ServerSession* session(SessionId id);
  const ServerSession* session(SessionId id) const;
  std::vector<SessionId> sessionIds() const;
  /// Sessions counted against the limit (not the ones refused as BUSY).
  std::size_t activeSessions() const;
  /// The session that holds control, 0 if none.
  SessionId controlHolder() const { return holder_; }
  std::optional<SessionTime> nextDeadline() const;

 private:
  friend class ServerSession;
  void emit(ServerEvent e) { events_.push_back(std::move(e)); }
  /// Answers that come without a time (stateChanged, upload verdicts) use the latest time seen.
  void advance(SessionTime now) { now_ = std::max(now_, now); }
  void log(SessionId session, std::string text);
  /// Releases control if `id` held it and tells the other sessions.
  void releaseControl(SessionId id);
  void broadcastControlState(SessionId except);
  template <typename F>
  void guarded(ServerSession& s, F&& f);

  ServerConfig config_;
  ControllerView view_;
  SessionId nextId_ = 1;
  SessionId holder_ = 0;
  SessionTime now_{};
  std::map<SessionId, std::unique_ptr<ServerSession>> sessions_;
  std::deque<ServerEvent> events_;
};

}  // namespace fivebar::link
