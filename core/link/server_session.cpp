#include "core/link/server_session.hpp"

#include <algorithm>
#include <exception>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/common/utf8.hpp"
#include "core/link/challenge_response.hpp"
#include "core/link/json_text.hpp"

namespace fivebar::link {

namespace {

using namespace std::chrono_literals;

std::string typeName(MessageType type) {
  return std::string(messageTypeName(type));
}

std::uint64_t nanos(SessionTime t) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch());
  return ns.count() < 0 ? 0 : static_cast<std::uint64_t>(ns.count());
}

/// Requests only the controlling session may send.
bool needsControl(MessageType type) {
  return type == MessageType::kSetParams || type == MessageType::kArm ||
         type == MessageType::kStart || type == MessageType::kResetFault;
}

bool isStateCommand(MessageType type) {
  return type == MessageType::kArm || type == MessageType::kDisarm || type == MessageType::kStart ||
         type == MessageType::kStop || type == MessageType::kResetFault;
}

const std::vector<std::string>& engineTraceUnits() {
  static const std::vector<std::string> units{
      "s",     "m",     "m",     "m/s",   "m/s", "m/s^2", "m/s^2", "m",   "m",   "m/s", "m/s",
      "m/s^2", "m/s^2", "m/s^2", "m/s^2", "m",   "rad",   "rad",   "N*m", "N*m", "1",   "1"};
  return units;
}

}  // namespace

ServerConfig ServerConfig::withEngineColumns() {
  ServerConfig c;
  for (std::string_view column : kTraceColumns) c.traceColumns.emplace_back(column);
  c.traceUnits = engineTraceUnits();
  c.legacyColumns = kTraceColumnsV1;
  return c;
}

std::string_view sessionPhaseName(SessionPhase phase) {
  switch (phase) {
    case SessionPhase::kHandshake:
      return "handshake";
    case SessionPhase::kAuthenticating:
      return "authenticating";
    case SessionPhase::kAuthFailing:
      return "auth_failing";
    case SessionPhase::kEstablished:
      return "established";
    case SessionPhase::kClosing:
      return "closing";
    case SessionPhase::kClosed:
      return "closed";
  }
  return "unknown";
}

bool legalPhaseChange(SessionPhase from, SessionPhase to) {
  using P = SessionPhase;
  if (from == to) return true;
  if (to == P::kClosed) return true;
  switch (from) {
    case P::kHandshake:
      return to == P::kAuthenticating || to == P::kEstablished || to == P::kClosing;
    case P::kAuthenticating:
      return to == P::kAuthFailing || to == P::kEstablished || to == P::kClosing;
    case P::kAuthFailing:
    case P::kEstablished:
      return to == P::kClosing;
    case P::kClosing:
    case P::kClosed:
      return false;
  }
  return false;
}

ParamViolation sanitizedViolation(ParamViolation v) {
  v.field = toValidUtf8(v.field, kMaxViolationTextBytes);
  v.bound = toValidUtf8(v.bound, kMaxViolationTextBytes);
  v.message = toValidUtf8(v.message, kMaxViolationTextBytes);
  if (v.message.empty()) v.message = "rejected (no reason given)";
  bool compact =
      !v.value.empty() && v.value.size() <= kMaxViolationTextBytes && isValidUtf8(v.value);
  if (compact) {
    Decoded<nlohmann::json> parsed = parseJsonStrict(v.value, "value");
    compact = parsed.ok() && dumpJson(parsed.value()) == v.value;
  }
  if (!compact) {
    // The value's text as a JSON string, cut so that the quoted text fits the bound.
    std::string text = toValidUtf8(v.value, kMaxViolationTextBytes / 2 - 8);
    v.value = dumpJson(nlohmann::json(text));
    if (v.value.size() > kMaxViolationTextBytes) v.value = "null";
  }
  return v;
}

// ---- ServerSession ----

ServerSession::ServerSession(ServerCore& core, SessionId id, SessionTime now, bool overLimit)
    : core_(core), id_(id), overLimit_(overLimit), acceptedAt_(now), lastRx_(now) {}

SessionRole ServerSession::role() const {
  return core_.holder_ == id_ ? SessionRole::kController : SessionRole::kObserver;
}

std::string ServerSession::label() const {
  std::string s = "session " + std::to_string(id_);
  if (!name_.empty()) s += " (" + name_ + ")";
  return s;
}

ByteView ServerSession::output() const {
  return ByteView(out_.data() + outPos_, out_.size() - outPos_);
}

void ServerSession::consumeOutput(std::size_t n) {
  outPos_ += std::min(n, out_.size() - outPos_);
  if (outPos_ == out_.size()) {
    out_.clear();
    outPos_ = 0;
  } else if (outPos_ > (std::size_t{1} << 20)) {
    out_.erase(out_.begin(), out_.begin() + static_cast<std::ptrdiff_t>(outPos_));
    outPos_ = 0;
  }
}

bool ServerSession::wantsInput() const {
  if (phase_ == SessionPhase::kClosing || phase_ == SessionPhase::kClosed) return false;
  return queue_.size() < core_.config_.maxQueuedRequests;
}

bool ServerSession::finished() const {
  return phase_ == SessionPhase::kClosed ||
         (phase_ == SessionPhase::kClosing && outPos_ == out_.size());
}

std::optional<SessionTime> ServerSession::nextDeadline() const {
  const ServerConfig& cfg = core_.config_;
  std::optional<SessionTime> next;
  auto consider = [&next](SessionTime t) {
    if (!next || t < *next) next = t;
  };
  switch (phase_) {
    case SessionPhase::kHandshake:
    case SessionPhase::kAuthenticating:
      consider(acceptedAt_ + std::chrono::milliseconds(kHandshakeTimeoutMs));
      if (overLimit_) consider(acceptedAt_ + cfg.busyDeadline);
      break;
    case SessionPhase::kAuthFailing:
      consider(authFailAt_);
      break;
    case SessionPhase::kEstablished:
      consider(lastRx_ + std::chrono::milliseconds(timing_.timeoutMs));
      consider(lastHeartbeat_ ? *lastHeartbeat_ + std::chrono::milliseconds(timing_.periodMs)
                              : lastRx_);
      if (outstanding_) consider(outstanding_->deadline);
      if (pendingRows_ > 0) consider(pendingSince_ + 20ms);
      break;
    case SessionPhase::kClosing:
      if (outPos_ < out_.size()) consider(closingAt_ + cfg.closingDeadline);
      break;
    case SessionPhase::kClosed:
      break;
  }
  return next;
}

void ServerSession::setPhase(SessionPhase to) {
  if (!legalPhaseChange(phase_, to)) {
    throw std::logic_error("server session: phase " + std::string(sessionPhaseName(phase_)) +
                           " cannot become " + std::string(sessionPhaseName(to)));
  }
  phase_ = to;
}

void ServerSession::send(const Message& m) {
  if (phase_ == SessionPhase::kClosed) return;
  Bytes frame;
  try {
    if (const auto* e = std::get_if<ErrorMessage>(&m)) {
      ErrorMessage clean = *e;
      clean.text = toValidUtf8(e->text, kMaxErrorTextBytes);
      frame = clean.encode(outSeq_);
    } else if (const auto* r = std::get_if<ParamsRejected>(&m)) {
      ParamsRejected clean;
      clean.requestSeq = r->requestSeq;
      for (const ParamViolation& v : r->violations) {
        if (clean.violations.size() == kMaxViolations) break;
        clean.violations.push_back(sanitizedViolation(v));
      }
      if (clean.violations.empty()) {
        clean.violations.push_back({"", "", "null", "rejected (no reason given)"});
      }
      frame = clean.encode(outSeq_);
    } else {
      frame = encodeMessage(m, outSeq_);
    }
  } catch (const std::exception& e) {
    // An answer that does not encode is a bug of this server: say so instead.
    ErrorMessage internal{ErrorCode::kInternal, false, kNoRequest,
                          toValidUtf8(std::string("the server could not encode its ") +
                                          typeName(messageTypeOf(m)) + ": " + e.what(),
                                      kMaxErrorTextBytes)};
    frame = internal.encode(outSeq_);
  }
  ++outSeq_;
  out_.insert(out_.end(), frame.begin(), frame.end());
  if (out_.size() - outPos_ > core_.config_.maxOutputBacklog) {
    // The client does not read: nothing more can reach it, the session ends here.
    core_.log(id_, label() + ": more than " + std::to_string(core_.config_.maxOutputBacklog >> 20) +
                       " MiB of output unread, the connection is dropped");
    close(StateReason::kConnectionLost);
    setPhase(SessionPhase::kClosed);
    out_.clear();
    outPos_ = 0;
  }
}

void ServerSession::fail(ErrorCode code, std::uint32_t seq, const std::string& text) {
  core_.log(id_, label() + ": " + std::string(errorCodeName(code)) + ", the session ends: " + text);
  send(ErrorMessage{code, true, seq, text});
  StateReason reason = StateReason::kConnectionLost;
  if (code == ErrorCode::kWatchdogTimeout) reason = StateReason::kWatchdogTimeout;
  close(reason);
}

void ServerSession::refuse(std::uint32_t seq, const std::string& text) {
  send(ErrorMessage{ErrorCode::kCommandRefused, false, seq, text});
}

void ServerSession::close(std::optional<StateReason> lost) {
  if (phase_ == SessionPhase::kClosing || phase_ == SessionPhase::kClosed) return;
  const bool established = phase_ == SessionPhase::kEstablished;
  setPhase(SessionPhase::kClosing);
  closingAt_ = core_.now_;
  queue_.clear();
  outstanding_.reset();
  pending_.clear();
  pendingRows_ = 0;
  decimation_ = 0;
  if (established && core_.holder_ == id_) {
    if (lost) core_.emit(server_event::ControlLost{id_, *lost});
    core_.releaseControl(id_);
  }
}

void ServerSession::transportClosed(SessionTime /*now*/) {
  if (phase_ == SessionPhase::kClosed) return;
  if (auto e = decoder_.finish()) core_.log(id_, label() + ": " + e->message);
  close(StateReason::kConnectionLost);
  setPhase(SessionPhase::kClosed);
  out_.clear();
  outPos_ = 0;
}

void ServerSession::protocolError(ErrorCode code, const std::string& text, std::uint32_t seq,
                                  SessionTime now) {
  if (phase_ != SessionPhase::kEstablished) {
    fail(code, seq, text);
    return;
  }
  if (budget_.record(now)) {
    fail(ErrorCode::kTooManyErrors, kNoRequest,
         std::to_string(ErrorBudget::kMaxErrors) + " errors within " +
             std::to_string(ErrorBudget::kWindow.count()) + " s; last: " + text);
    return;
  }
  send(ErrorMessage{code, false, seq, text});
}

void ServerSession::receive(ByteView bytes, SessionTime now) {
  if (phase_ == SessionPhase::kClosing || phase_ == SessionPhase::kClosed ||
      phase_ == SessionPhase::kAuthFailing) {
    return;
  }
  decoder_.feed(bytes);
  pump(now);
}

void ServerSession::pump(SessionTime now) {
  while (phase_ != SessionPhase::kClosing && phase_ != SessionPhase::kClosed &&
         phase_ != SessionPhase::kAuthFailing && queue_.size() < core_.config_.maxQueuedRequests) {
    std::optional<DecoderEvent> ev = decoder_.next();
    if (!ev) return;
    if (const auto* frame = std::get_if<Frame>(&*ev)) {
      lastRx_ = now;
      onFrame(*frame, now);
      continue;
    }
    const FrameError& e = std::get<FrameError>(*ev);
    if (e.fatal) {
      fail(e.code, kNoRequest, e.message);
    } else {
      protocolError(e.code, e.message, kNoRequest, now);
    }
  }
}

void ServerSession::onFrame(const Frame& frame, SessionTime now) {
  // A SET_PARAMS payload (up to 1 MiB of JSON) is parsed with the validation, off the network
  // thread: here it is taken as it came.
  Decoded<Message> d =
      frame.type == static_cast<std::uint8_t>(MessageType::kSetParams)
          ? Decoded<Message>(Message(SetParams{std::string(asText(frame.payload))}))
          : decodeMessage(frame);
  if (!d) {
    if (frame.type == static_cast<std::uint8_t>(MessageType::kError)) {
      core_.log(id_, label() + " sent a malformed ERROR: " + d.error().message);
      return;
    }
    protocolError(d.error().code, d.error().message, frame.sequence, now);
    return;
  }
  const Message& m = d.value();
  const MessageType type = messageTypeOf(m);
  if (messageDirection(type) == Direction::kServerToClient) {
    protocolError(ErrorCode::kUnexpectedMessage,
                  "expected a client message, got " + typeName(type) + " (a server message)",
                  frame.sequence, now);
    return;
  }
  // Not requests: handled at once, in every phase they are allowed in.
  if (const auto* e = std::get_if<ErrorMessage>(&m)) {
    core_.log(id_, label() + ": ERROR " + std::string(errorCodeName(e->code)) + ": " + e->text);
    if (e->fatal) close(StateReason::kConnectionLost);
    return;
  }
  if (std::holds_alternative<Bye>(m)) {
    close(StateReason::kClientBye);
    return;
  }
  if (phase_ != SessionPhase::kEstablished) {
    if (!allowedDuringHandshake(type)) {
      fail(ErrorCode::kUnexpectedMessage, frame.sequence,
           "expected HELLO or AUTH_RESPONSE during the handshake, got " + typeName(type));
      return;
    }
    onHandshake(frame.sequence, m, now);
    return;
  }
  if (const auto* hb = std::get_if<Heartbeat>(&m)) {
    peerSentNs_ = hb->sentNs;
    return;
  }
  if (type == MessageType::kHello || type == MessageType::kAuthResponse) {
    protocolError(ErrorCode::kUnexpectedMessage, "expected no " + typeName(type) + " after WELCOME",
                  frame.sequence, now);
    return;
  }
  if (outstanding_ || !queue_.empty()) {
    queue_.push_back({frame.sequence, m});
    return;
  }
  request(frame.sequence, m, now);
}

void ServerSession::onHandshake(std::uint32_t seq, const Message& m, SessionTime now) {
  const ServerConfig& cfg = core_.config_;
  if (const auto* h = std::get_if<Hello>(&m)) {
    if (phase_ != SessionPhase::kHandshake) {
      fail(ErrorCode::kUnexpectedMessage, seq, "expected AUTH_RESPONSE, got HELLO");
      return;
    }
    if (h->protocolVersion != kProtocolVersion) {
      fail(ErrorCode::kUnsupportedVersion, seq,
           "expected protocol version 1, got " + std::to_string(h->protocolVersion));
      return;
    }
    name_ = h->clientName;
    if (overLimit_) {
      fail(ErrorCode::kBusy, seq,
           "connection limit " + std::to_string(cfg.maxSessions) + " reached");
      return;
    }
    minor_ = std::min<std::uint16_t>(h->protocolMinor, kProtocolMinor);
    timing_ = negotiateHeartbeat(h->heartbeatPeriodMs, h->watchdogTimeoutMs);
    if (cfg.secret) {
      serverNonce_ = randomNonce();
      send(AuthChallenge{AuthAlgorithm::kHmacSha256, serverNonce_});
      setPhase(SessionPhase::kAuthenticating);
    } else {
      welcome(std::nullopt);
    }
    return;
  }
  if (const auto* r = std::get_if<AuthResponse>(&m)) {
    if (phase_ != SessionPhase::kAuthenticating) {
      fail(ErrorCode::kUnexpectedMessage, seq,
           cfg.secret ? "expected HELLO, got AUTH_RESPONSE"
                      : "expected HELLO, got AUTH_RESPONSE (this server needs no authentication)");
      return;
    }
    const Mac want = clientMac(*cfg.secret, serverNonce_, r->clientNonce, name_);
    if (!macEqual(want, r->mac)) {
      core_.log(id_, label() + ": authentication failed (answered after " +
                         std::to_string(cfg.authFailureDelay.count()) + " ms)");
      setPhase(SessionPhase::kAuthFailing);
      authFailAt_ = now + cfg.authFailureDelay;
      authFailSeq_ = seq;
      return;
    }
    welcome(serverProof(*cfg.secret, serverNonce_, r->clientNonce, name_));
    return;
  }
  // WELCOME or AUTH_CHALLENGE are server messages (refused before); nothing else is allowed.
  fail(ErrorCode::kUnexpectedMessage, seq,
       "expected HELLO or AUTH_RESPONSE during the handshake, got " + typeName(messageTypeOf(m)));
}

void ServerSession::welcome(const std::optional<Mac>& proof) {
  const ServerConfig& cfg = core_.config_;
  Welcome w;
  w.serverName = cfg.serverName;
  w.robot = cfg.robot;
  w.units = cfg.units;
  w.capabilities = cfg.capabilities;
  w.sampleTime = cfg.sampleTime;
  const auto n = static_cast<std::ptrdiff_t>(columns());
  w.traceColumns.assign(cfg.traceColumns.begin(), cfg.traceColumns.begin() + n);
  w.traceUnits.assign(
      cfg.traceUnits.begin(),
      cfg.traceUnits.begin() + std::min(n, static_cast<std::ptrdiff_t>(cfg.traceUnits.size())));
  w.heartbeatPeriodMs = timing_.periodMs;
  w.watchdogTimeoutMs = timing_.timeoutMs;
  w.maxFrameSize = static_cast<std::uint32_t>(kMaxFrameSize);
  w.state = core_.view_.state;
  w.paramsHash = core_.view_.paramsHash;
  w.serverProof = proof;
  if (minor_ >= 1) {
    w.protocolMinor = minor_;
    w.sessionId = id_;
    w.role = SessionRole::kObserver;
    w.maxSessions = cfg.maxSessions;
  }
  send(w);
  setPhase(SessionPhase::kEstablished);
  lastHeartbeat_.reset();
  core_.log(id_, label() + " established (protocol 1." + std::to_string(minor_) + ", " +
                     (proof ? "authenticated" : "not authenticated") + ")");
}

void ServerSession::request(std::uint32_t seq, const Message& m, SessionTime now) {
  const ServerConfig& cfg = core_.config_;
  const MessageType type = messageTypeOf(m);
  if (needsControl(type) && role() != SessionRole::kController) {
    refuse(seq, typeName(type) +
                    " refused: this session is an observer (send CONTROL to take "
                    "control)");
    return;
  }
  if (isStateCommand(type)) {
    if ((type == MessageType::kStop || type == MessageType::kDisarm) &&
        role() != SessionRole::kController) {
      core_.log(id_,
                typeName(type) + " from " + label() + ", an observer: emergency action, forwarded");
    }
    outstanding_ = Outstanding{type, seq, now + cfg.commandDeadline};
    core_.emit(server_event::Command{id_, seq, type});
    return;
  }
  if (const auto* sp = std::get_if<SetParams>(&m)) {
    outstanding_ = Outstanding{type, seq, now + cfg.uploadDeadline};
    core_.emit(server_event::Upload{id_, seq, sp->json});
    return;
  }
  if (std::holds_alternative<GetParams>(m)) {
    send(Params{seq, core_.view_.paramsHash, core_.view_.paramsJson});
    return;
  }
  if (std::holds_alternative<GetState>(m)) {
    const ControllerState s = core_.view_.state;
    send(State{seq, s, s, StateReason::kReport, core_.view_.cycle});
    return;
  }
  if (const auto* c = std::get_if<Control>(&m)) {
    control(seq, *c);
    return;
  }
  if (const auto* s = std::get_if<Subscribe>(&m)) {
    subscribe(seq, *s);
    return;
  }
  if (std::holds_alternative<Unsubscribe>(m)) {
    decimation_ = 0;
    pending_.clear();
    pendingRows_ = 0;
    send(Subscribed{seq, 0, 0, 0});
    return;
  }
  protocolError(ErrorCode::kUnexpectedMessage, "expected a client request, got " + typeName(type),
                seq, now);
}

void ServerSession::control(std::uint32_t seq, const Control& c) {
  ServerCore& core = core_;
  if (minor_ < 1) {
    refuse(seq,
           "CONTROL refused: this session said protocol 1.0 in HELLO (send protocol_minor 1 to "
           "use roles)");
    return;
  }
  const SessionId holder = core.holder_;
  auto answer = [&] {
    const SessionId h = core.holder_;
    send(ControlState{seq, role(), h != 0, h});
  };
  if (c.action == ControlAction::kTake) {
    if (holder == id_) {
      answer();
      return;
    }
    if (holder != 0) {
      const ServerSession* other = core.session(holder);
      refuse(seq,
             "CONTROL refused: " + (other ? other->label() : "session " + std::to_string(holder)) +
                 " holds control");
      return;
    }
    core.holder_ = id_;
    core.log(id_, label() + " took control");
    answer();
    core.broadcastControlState(id_);
    return;
  }
  if (holder != id_) {
    answer();
    return;
  }
  const ControllerState s = core.view_.state;
  if (s == ControllerState::kArmed || s == ControllerState::kRunning) {
    refuse(seq, "CONTROL release refused: state " + std::string(controllerStateName(s)) +
                    "; STOP or DISARM first");
    return;
  }
  core.holder_ = 0;
  core.log(id_, label() + " released control");
  answer();
  core.broadcastControlState(id_);
}

void ServerSession::subscribe(std::uint32_t seq, const Subscribe& s) {
  const ServerConfig& cfg = core_.config_;
  decimation_ = s.decimation;
  const double perFrame = 0.02 / (cfg.sampleTime * s.decimation);
  const auto chosen =
      static_cast<std::uint32_t>(std::clamp(perFrame, 1.0, double{kMaxTelemetryRows}));
  rowsPerFrame_ = s.maxRowsPerFrame != 0 ? s.maxRowsPerFrame : static_cast<std::uint16_t>(chosen);
  firstCycle_ = core_.view_.cycle + 1;
  pending_.clear();
  pendingRows_ = 0;
  pendingFirst_ = 0;
  send(Subscribed{seq, decimation_, rowsPerFrame_, static_cast<std::uint16_t>(columns())});
  core_.emit(server_event::Subscribed{id_, decimation_});
}

void ServerSession::answered(SessionTime now) {
  outstanding_.reset();
  drainQueue(now);
}

void ServerSession::drainQueue(SessionTime now) {
  // With a full queue the peer's frames waited unread: the watchdog restarts when reading does.
  if (queue_.size() >= core_.config_.maxQueuedRequests) lastRx_ = std::max(lastRx_, now);
  while (!outstanding_ && !queue_.empty() && phase_ == SessionPhase::kEstablished) {
    QueuedRequest q = std::move(queue_.front());
    queue_.pop_front();
    request(q.seq, q.message, now);
  }
  // Frames left in the decoder while the queue was full.
  if (phase_ == SessionPhase::kEstablished && !outstanding_) pump(now);
}

void ServerSession::tick(SessionTime now) {
  const ServerConfig& cfg = core_.config_;
  switch (phase_) {
    case SessionPhase::kHandshake:
    case SessionPhase::kAuthenticating:
      if (overLimit_ && now >= acceptedAt_ + cfg.busyDeadline) {
        fail(ErrorCode::kBusy, kNoRequest,
             "connection limit " + std::to_string(cfg.maxSessions) + " reached");
      } else if (now - acceptedAt_ > std::chrono::milliseconds(kHandshakeTimeoutMs)) {
        fail(ErrorCode::kHandshakeTimeout, kNoRequest,
             "expected WELCOME within " + std::to_string(kHandshakeTimeoutMs / 1000) +
                 " s of connecting");
      }
      return;
    case SessionPhase::kAuthFailing:
      if (now >= authFailAt_) {
        fail(ErrorCode::kAuthFailed, authFailSeq_,
             "expected the MAC of the shared secret, got another");
      }
      return;
    case SessionPhase::kEstablished:
      break;
    case SessionPhase::kClosing:
      if (now - closingAt_ >= cfg.closingDeadline) {
        // The peer does not read its last frames: give up on them.
        setPhase(SessionPhase::kClosed);
        out_.clear();
        outPos_ = 0;
      }
      return;
    case SessionPhase::kClosed:
      return;
  }
  if (outstanding_ && now >= outstanding_->deadline) {
    const Outstanding o = *outstanding_;
    send(ErrorMessage{ErrorCode::kInternal, false, o.seq,
                      o.type == MessageType::kSetParams
                          ? "no verdict on the upload within " +
                                std::to_string(cfg.uploadDeadline.count()) + " ms"
                          : "the control loop did not answer " + typeName(o.type) + " within " +
                                std::to_string(cfg.commandDeadline.count()) + " ms"});
    answered(now);
    if (phase_ != SessionPhase::kEstablished) return;
  }
  // With a full queue the peer's frames wait unread in the transport: that is the server's
  // doing, not a dead link.
  const bool backpressured = queue_.size() >= cfg.maxQueuedRequests;
  if (!backpressured && now - lastRx_ > std::chrono::milliseconds(timing_.timeoutMs)) {
    fail(ErrorCode::kWatchdogTimeout, kNoRequest,
         "expected a frame within " + std::to_string(timing_.timeoutMs) + " ms, got none");
    return;
  }
  if (!lastHeartbeat_ || now - *lastHeartbeat_ >= std::chrono::milliseconds(timing_.periodMs)) {
    send(Heartbeat{nanos(now), peerSentNs_});
    lastHeartbeat_ = now;
  }
  if (pendingRows_ > 0 && now - pendingSince_ >= 20ms) flushTelemetry();
}

void ServerSession::telemetryRow(std::uint64_t cycle, std::span<const double> values,
                                 SessionTime now) {
  if (decimation_ == 0 || phase_ != SessionPhase::kEstablished) return;
  if (cycle < firstCycle_ || (cycle - firstCycle_) % decimation_ != 0) return;
  const std::uint64_t seq = (cycle - firstCycle_) / decimation_;
  if (pendingRows_ > 0 && seq != pendingFirst_ + pendingRows_) flushTelemetry();
  if (pendingRows_ == 0) {
    pendingFirst_ = seq;
    pendingSince_ = now;
  }
  const std::size_t n = columns();
  for (std::size_t i = 0; i < n; ++i) {
    pending_.push_back(i < values.size() ? values[i] : 0.0);
  }
  if (++pendingRows_ >= rowsPerFrame_) flushTelemetry();
}

std::size_t ServerSession::columns() const {
  const ServerConfig& cfg = core_.config_;
  const std::size_t all = cfg.traceColumns.size();
  if (minor_ >= kSdotMinor || cfg.legacyColumns == 0) return all;
  return std::min(cfg.legacyColumns, all);
}

void ServerSession::flushTelemetry() {
  if (pendingRows_ == 0) return;
  if (out_.size() - outPos_ < core_.config_.maxTelemetryBacklog) {
    Telemetry t;
    t.firstRowSeq = pendingFirst_;
    t.columnCount = static_cast<std::uint16_t>(columns());
    t.rowCount = pendingRows_;
    t.values = std::move(pending_);
    send(t);
  }
  // else: the client does not keep up; these rows are lost (a gap of the row sequence).
  pending_.clear();
  pendingRows_ = 0;
}

void ServerSession::controlStateChanged() {
  if (phase_ != SessionPhase::kEstablished || minor_ < 1) return;
  const SessionId h = core_.holder_;
  send(ControlState{kNoRequest, role(), h != 0, h});
}

// ---- ServerCore ----

ServerCore::ServerCore(ServerConfig config) : config_(std::move(config)) {
  if (config_.traceColumns.empty()) {
    const ServerConfig engine = ServerConfig::withEngineColumns();
    config_.traceColumns = engine.traceColumns;
    config_.traceUnits = engine.traceUnits;
    config_.legacyColumns = engine.legacyColumns;
  }
  if (config_.maxSessions == 0) config_.maxSessions = 1;
}

std::optional<SessionId> ServerCore::accept(SessionTime now) {
  advance(now);
  std::size_t refusing = 0;
  for (const auto& [id, s] : sessions_) {
    if (s->overLimit_ && !s->finished()) ++refusing;
  }
  const bool over = activeSessions() >= config_.maxSessions;
  if (over && refusing >= config_.maxRefusing) return std::nullopt;
  const SessionId id = nextId_++;
  if (nextId_ == 0) nextId_ = 1;
  sessions_[id] = std::make_unique<ServerSession>(*this, id, now, over);
  return id;
}

template <typename F>
void ServerCore::guarded(ServerSession& s, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    const std::string what = toValidUtf8(e.what(), 1000);
    log(s.id_, s.label() + ": internal error, the session ends: " + what);
    try {
      if (s.phase_ != SessionPhase::kClosing && s.phase_ != SessionPhase::kClosed) {
        s.fail(ErrorCode::kInternal, kNoRequest, "internal error of the server: " + what);
      }
    } catch (const std::exception&) {
      s.phase_ = SessionPhase::kClosed;
    }
  }
}

void ServerCore::receive(SessionId id, ByteView bytes, SessionTime now) {
  advance(now);
  ServerSession* s = session(id);
  if (!s) return;
  guarded(*s, [&] { s->receive(bytes, now); });
}

void ServerCore::transportClosed(SessionId id, SessionTime now) {
  advance(now);
  ServerSession* s = session(id);
  if (!s) return;
  guarded(*s, [&] { s->transportClosed(now); });
  s->phase_ = SessionPhase::kClosed;
}

void ServerCore::tick(SessionTime now) {
  advance(now);
  for (auto& [id, s] : sessions_) {
    ServerSession& session = *s;
    guarded(session, [&] { session.tick(now); });
  }
}

void ServerCore::remove(SessionId id) {
  auto it = sessions_.find(id);
  if (it == sessions_.end()) return;
  if (holder_ == id) releaseControl(id);
  sessions_.erase(it);
}

void ServerCore::setController(ControllerState state, std::uint64_t cycle) {
  view_.state = state;
  view_.cycle = cycle;
}

void ServerCore::setActiveParams(std::string hash, std::string json) {
  view_.paramsHash = std::move(hash);
  view_.paramsJson = std::move(json);
}

void ServerCore::stateChanged(const State& st, SessionId session) {
  view_.state = st.state;
  for (auto& [id, s] : sessions_) {
    ServerSession& target = *s;
    if (target.phase_ != SessionPhase::kEstablished) continue;
    const SessionId sid = id;  // (clang 14 does not capture structured bindings)
    guarded(target, [&] {
      const bool answer = sid == session && target.outstanding_ &&
                          target.outstanding_->seq == st.requestSeq &&
                          isStateCommand(target.outstanding_->type);
      State copy = st;
      if (!answer) copy.requestSeq = kNoRequest;
      target.send(copy);
      if (answer) target.answered(now_);
    });
  }
}

void ServerCore::commandRefused(SessionId session, std::uint32_t requestSeq,
                                std::string_view text) {
  ServerSession* s = this->session(session);
  if (!s || s->phase_ != SessionPhase::kEstablished) return;
  guarded(*s, [&] {
    s->refuse(requestSeq, std::string(text));
    if (s->outstanding_ && s->outstanding_->seq == requestSeq) s->answered(now_);
  });
}

void ServerCore::uploadAccepted(SessionId session, std::uint32_t requestSeq,
                                std::uint64_t appliedCycle, const std::string& hash,
                                const std::string& json) {
  setActiveParams(hash, json);
  for (auto& [id, s] : sessions_) {
    ServerSession& target = *s;
    if (target.phase_ != SessionPhase::kEstablished) continue;
    const SessionId sid = id;  // (clang 14 does not capture structured bindings)
    guarded(target, [&] {
      const bool answer = sid == session && target.outstanding_ &&
                          target.outstanding_->seq == requestSeq &&
                          target.outstanding_->type == MessageType::kSetParams;
      if (answer) {
        target.send(ParamsAccepted{requestSeq, appliedCycle, hash});
        target.answered(now_);
      } else {
        target.send(Params{kNoRequest, hash, json});
      }
    });
  }
}

void ServerCore::uploadRejected(SessionId session, std::uint32_t requestSeq,
                                std::vector<ParamViolation> violations) {
  ServerSession* s = this->session(session);
  if (!s || s->phase_ != SessionPhase::kEstablished || !s->outstanding_ ||
      s->outstanding_->seq != requestSeq) {
    return;
  }
  guarded(*s, [&] {
    ParamsRejected r;
    r.requestSeq = requestSeq;
    r.violations = std::move(violations);
    s->send(r);
    s->answered(now_);
  });
}

void ServerCore::uploadBadPayload(SessionId session, std::uint32_t requestSeq,
                                  std::string_view text) {
  ServerSession* s = this->session(session);
  if (!s || s->phase_ != SessionPhase::kEstablished || !s->outstanding_ ||
      s->outstanding_->seq != requestSeq) {
    return;
  }
  guarded(*s, [&] {
    s->outstanding_.reset();
    s->protocolError(ErrorCode::kBadPayload, std::string(text), requestSeq, now_);
    s->drainQueue(now_);
  });
}

void ServerCore::uploadFailed(SessionId session, std::uint32_t requestSeq, std::string_view text) {
  ServerSession* s = this->session(session);
  if (!s || s->phase_ != SessionPhase::kEstablished || !s->outstanding_ ||
      s->outstanding_->seq != requestSeq) {
    return;
  }
  guarded(*s, [&] {
    s->send(ErrorMessage{ErrorCode::kInternal, false, requestSeq, std::string(text)});
    s->answered(now_);
  });
}

void ServerCore::telemetryRow(std::uint64_t cycle, std::span<const double> values,
                              SessionTime now) {
  advance(now);
  for (auto& [id, s] : sessions_) {
    ServerSession& target = *s;
    if (target.decimation_ == 0) continue;
    guarded(target, [&] { target.telemetryRow(cycle, values, now); });
  }
}

std::optional<ServerEvent> ServerCore::nextEvent() {
  if (events_.empty()) return std::nullopt;
  ServerEvent e = std::move(events_.front());
  events_.pop_front();
  return e;
}

ServerSession* ServerCore::session(SessionId id) {
  auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : it->second.get();
}

const ServerSession* ServerCore::session(SessionId id) const {
  auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : it->second.get();
}

std::vector<SessionId> ServerCore::sessionIds() const {
  std::vector<SessionId> ids;
  ids.reserve(sessions_.size());
  for (const auto& [id, s] : sessions_) ids.push_back(id);
  return ids;
}

std::size_t ServerCore::activeSessions() const {
  std::size_t n = 0;
  for (const auto& [id, s] : sessions_) {
    if (!s->overLimit_ && s->phase_ != SessionPhase::kClosing &&
        s->phase_ != SessionPhase::kClosed) {
      ++n;
    }
  }
  return n;
}

std::optional<SessionTime> ServerCore::nextDeadline() const {
  std::optional<SessionTime> next;
  for (const auto& [id, s] : sessions_) {
    const auto t = s->nextDeadline();
    if (t && (!next || *t < *next)) next = t;
  }
  return next;
}

void ServerCore::log(SessionId session, std::string text) {
  emit(server_event::Log{session, toValidUtf8(text, 4096)});
}

void ServerCore::releaseControl(SessionId id) {
  if (holder_ != id) return;
  holder_ = 0;
  broadcastControlState(id);
}

void ServerCore::broadcastControlState(SessionId except) {
  for (auto& [id, s] : sessions_) {
    if (id == except) continue;
    ServerSession& target = *s;
    guarded(target, [&] { target.controlStateChanged(); });
  }
}

}  // namespace fivebar::link
