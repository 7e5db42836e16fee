#include "core/link/client_session.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/common/sha256.hpp"
#include "core/link/canonical_json.hpp"
#include "core/link/challenge_response.hpp"

namespace fivebar::link {

namespace {

std::string typeName(MessageType t) {
  return std::string(messageTypeName(t));
}

std::string shortHash(const std::string& h) {
  return h.substr(0, 12) + "…";
}

std::uint64_t nanos(ClientSession::TimePoint t) {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count());
}

ByteView bytesOf(const std::string& s) {
  return ByteView(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

/// The JSON pointer of the first value that differs between a and b ("" if they are equal).
std::optional<std::string> firstDifference(const nlohmann::json& a, const nlohmann::json& b) {
  if (a == b) return std::nullopt;
  const nlohmann::json patch = nlohmann::json::diff(a, b);
  if (patch.empty()) return std::string();
  return patch.front().value("path", std::string());
}

}  // namespace

std::optional<std::string> checkClientConfig(const ClientConfig& c) {
  if (!c.secret.empty() && c.secret.size() < kMinSecretSize)
    return "secret: expected at least " + std::to_string(kMinSecretSize) + " bytes, got " +
           std::to_string(c.secret.size());
  if (c.clientName.empty() || c.clientName.size() > kMaxNameBytes)
    return "client_name: expected 1.." + std::to_string(kMaxNameBytes) + " bytes, got " +
           std::to_string(c.clientName.size());
  return std::nullopt;
}

ClientSession::ClientSession(ClientConfig config, std::optional<Nonce> clientNonce)
    : config_(std::move(config)) {
  if (clientNonce)
    clientNonce_ = *clientNonce;
  else if (!config_.secret.empty())
    clientNonce_ = randomNonce();
}

// ---------------------------------------------------------------- life cycle

void ClientSession::start(TimePoint now) {
  if (phase_ != Phase::kNotStarted) return;
  if (const auto bad = checkClientConfig(config_)) {
    phase_ = Phase::kClosed;
    events_.push_back(client_event::Closed{*bad, true});
    return;
  }
  phase_ = Phase::kHandshake;
  phaseStart_ = now;
  lastRx_ = now;
  Hello h;
  h.clientName = config_.clientName;
  h.heartbeatPeriodMs = std::clamp<std::uint32_t>(config_.heartbeatPeriodMs, 1, kMaxHeartbeatMs);
  h.watchdogTimeoutMs = std::clamp<std::uint32_t>(config_.watchdogTimeoutMs, 1, kMaxHeartbeatMs);
  h.protocolMinor = config_.protocolMinor;
  send(h);
}

void ClientSession::transportClosed(std::string_view why) {
  if (phase_ == Phase::kClosed) return;
  lose(why.empty() ? std::string("the controller closed the connection") : std::string(why));
}

void ClientSession::close(std::string_view text) {
  if (phase_ == Phase::kHandshake || phase_ == Phase::kEstablished) {
    Bye b;
    b.text = std::string(text.substr(0, kMaxByeTextBytes));
    send(b);
  }
  phase_ = Phase::kClosed;
  pending_.clear();
  probeSeq_.reset();
  uploadSeq_.reset();
  verifySeq_.reset();
}

void ClientSession::lose(std::string why, bool final) {
  if (phase_ == Phase::kClosed) return;
  phase_ = Phase::kClosed;
  if (uploadSeq_ || verifySeq_) {
    UploadOutcome o;
    o.message = "upload not confirmed: " + why;
    uploadSeq_.reset();
    verifySeq_.reset();
    events_.push_back(client_event::UploadFinished{std::move(o)});
  }
  pending_.clear();
  probeSeq_.reset();
  events_.push_back(client_event::Closed{std::move(why), final});
}

bool ClientSession::refuse(std::string why) {
  refusal_ = std::move(why);
  return false;
}

// ---------------------------------------------------------------- sending

std::uint32_t ClientSession::send(const Message& m) {
  const std::uint32_t seq = txSeq_++;
  const Bytes b = encodeMessage(m, seq);
  out_.insert(out_.end(), b.begin(), b.end());
  return seq;
}

std::uint32_t ClientSession::sendTracked(const Message& m, MessageType type, TimePoint now,
                                         std::chrono::milliseconds timeout) {
  const std::uint32_t seq = send(m);
  pending_[seq] = Pending{type, now, timeout};
  return seq;
}

void ClientSession::sendError(ErrorCode code, bool fatal, std::uint32_t requestSeq,
                              const std::string& text) {
  ErrorMessage e;
  e.code = code;
  e.fatal = fatal;
  e.requestSeq = requestSeq;
  e.text = text.substr(0, kMaxErrorTextBytes);
  send(e);
}

void ClientSession::emitLog(std::string text, bool error) {
  events_.push_back(client_event::Log{std::move(text), error});
}

Bytes ClientSession::takeOutput() {
  Bytes b;
  b.swap(out_);
  return b;
}

std::vector<ClientEvent> ClientSession::takeEvents() {
  std::vector<ClientEvent> e;
  e.swap(events_);
  return e;
}

void ClientSession::sendHeartbeat(TimePoint now) {
  Heartbeat hb;
  hb.sentNs = nanos(now);
  hb.echoNs = peerSentNs_;
  send(hb);
  nextHeartbeat_ = now + std::chrono::milliseconds(welcome_ ? welcome_->heartbeatPeriodMs
                                                            : kDefaultHeartbeatPeriodMs);
}

bool ClientSession::upload(std::string json, TimePoint now) {
  if (!established()) return refuse("upload: expected an established session, got none");
  if (uploading()) return refuse("upload: the previous upload is not confirmed yet");
  const Decoded<std::string> h = parameterSetHash(json);
  if (!h) return refuse("upload: the set is not valid JSON: " + h.error().message);
  SetParams sp;
  sp.json = std::move(json);
  if (const auto bad = sp.check()) return refuse("upload: " + bad->message);
  uploadJson_ = sp.json;
  uploadHash_ = h.value();
  uploadOutcome_ = UploadOutcome{};
  const auto take = takeFirst(now);
  uploadSeq_ = sendTracked(sp, MessageType::kSetParams, now, kUploadTimeout);
  pending_[*uploadSeq_].takeSeq = take;
  emitLog("uploading the set (hash " + shortHash(uploadHash_) + ")", false);
  return true;
}

bool ClientSession::requestParams(TimePoint now) {
  if (!established()) return refuse("GET_PARAMS: expected an established session, got none");
  sendTracked(GetParams{}, MessageType::kGetParams, now);
  return true;
}

bool ClientSession::command(MessageType command, TimePoint now) {
  if (!established())
    return refuse(typeName(command) + ": expected a connected controller, got none");
  Message m;
  switch (command) {
    case MessageType::kArm:
      m = Arm{};
      break;
    case MessageType::kStart:
      m = Start{};
      break;
    case MessageType::kStop:
      m = Stop{};
      break;
    case MessageType::kDisarm:
      m = Disarm{};
      break;
    case MessageType::kResetFault:
      m = ResetFault{};
      break;
    default:
      return refuse(typeName(command) + ": expected ARM, START, STOP, DISARM or RESET_FAULT");
  }
  // STOP and DISARM are emergency actions every session may send; the others need control.
  const bool needsControl = command == MessageType::kArm || command == MessageType::kStart ||
                            command == MessageType::kResetFault;
  const auto take = needsControl ? takeFirst(now) : std::nullopt;
  const std::uint32_t seq = sendTracked(m, command, now);
  pending_[seq].takeSeq = take;
  return true;
}

std::optional<std::uint32_t> ClientSession::takeFirst(TimePoint now) {
  if (!rolesSupported_ || role_ == SessionRole::kController) return std::nullopt;
  if (takeInFlight_) return takeInFlight_;
  takeControl(now);
  return takeInFlight_;
}

bool ClientSession::takeControl(TimePoint now) {
  if (!established()) return refuse("CONTROL: expected an established session, got none");
  if (!rolesSupported_)
    return refuse("CONTROL: this controller speaks protocol 1.0 (no roles): it cannot be taken");
  Control c;
  c.action = ControlAction::kTake;
  takeInFlight_ = sendTracked(c, MessageType::kControl, now);
  pending_[*takeInFlight_].action = ControlAction::kTake;
  return true;
}

bool ClientSession::releaseControl(TimePoint now) {
  if (!established()) return refuse("CONTROL: expected an established session, got none");
  if (!rolesSupported_) return refuse("CONTROL: this controller speaks protocol 1.0 (no roles)");
  Control c;
  c.action = ControlAction::kRelease;
  const std::uint32_t seq = sendTracked(c, MessageType::kControl, now);
  pending_[seq].action = ControlAction::kRelease;
  return true;
}

void ClientSession::onControlState(const ControlState& c) {
  auto it = pending_.find(c.requestSeq);
  if (it != pending_.end()) pending_.erase(it);
  if (takeInFlight_ && *takeInFlight_ == c.requestSeq) takeInFlight_.reset();
  role_ = c.role;
  held_ = c.held;
  holder_ = c.holderSessionId;
  events_.push_back(client_event::RoleChanged{c});
}

std::string ClientSession::refusalText(const Pending& pd, const ErrorMessage& e) const {
  const std::string what = pd.type == MessageType::kSetParams ? "upload" : typeName(pd.type);
  const auto r = pd.takeSeq ? controlRefusals_.find(*pd.takeSeq) : controlRefusals_.end();
  if (r == controlRefusals_.end())
    return pd.type == MessageType::kSetParams ? "upload failed: " + e.text : e.text;
  // The observer's refusal says less than the CONTROL's: who holds control.
  std::string why = r->second;
  const std::string prefix = "CONTROL refused: ";
  if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
  return what + " refused: " + why;
}

bool ClientSession::subscribe(std::uint16_t decimation, TimePoint now) {
  config_.decimation = decimation;
  if (!established()) return refuse("SUBSCRIBE: expected an established session, got none");
  if (decimation == 0) {
    sendTracked(Unsubscribe{}, MessageType::kUnsubscribe, now);
  } else {
    Subscribe s;
    s.decimation = decimation;
    sendTracked(s, MessageType::kSubscribe, now);
  }
  return true;
}

// ---------------------------------------------------------------- time

void ClientSession::tick(TimePoint now) {
  if (phase_ == Phase::kHandshake) {
    if (now - phaseStart_ > kHandshakeTimeout)
      lose("no WELCOME within " + std::to_string(kHandshakeTimeout.count() / 1000) + " s");
    return;
  }
  if (!established()) return;
  const std::chrono::milliseconds watchdog(welcome_->watchdogTimeoutMs);
  if (now - lastRx_ > watchdog) {
    sendError(
        ErrorCode::kWatchdogTimeout, true, kNoRequest,
        "studio: no frame from the controller within " + std::to_string(watchdog.count()) + " ms");
    lose("no frame from the controller within " + std::to_string(watchdog.count()) +
         " ms (watchdog)");
    return;
  }
  for (const auto& [seq, pd] : pending_) {
    if (now - pd.sent > pd.timeout) {
      char secs[32];
      std::snprintf(secs, sizeof secs, "%g", static_cast<double>(pd.timeout.count()) / 1000.0);
      lose("no answer to " + typeName(pd.type) + " within " + secs + " s");
      return;
    }
  }
  if (now >= nextHeartbeat_) sendHeartbeat(now);
  if (!probeSeq_ && now >= nextProbe_) {
    nextProbe_ = now + kProbePeriod;
    probeSeq_ = sendTracked(GetState{}, MessageType::kGetState, now);
  }
}

// ---------------------------------------------------------------- receiving

void ClientSession::receive(std::string_view bytes, TimePoint now) {
  receive(ByteView(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), now);
}

void ClientSession::receive(ByteView bytes, TimePoint now) {
  if (phase_ != Phase::kHandshake && phase_ != Phase::kEstablished) return;
  decoder_.feed(bytes);
  while (phase_ == Phase::kHandshake || phase_ == Phase::kEstablished) {
    auto ev = decoder_.next();
    if (!ev) break;
    if (const auto* err = std::get_if<FrameError>(&*ev)) {
      onFrameError(*err, kNoRequest, now);
      continue;
    }
    const Frame& f = std::get<Frame>(*ev);
    lastRx_ = now;  // the watchdog restarts on every frame that passed the checks
    Decoded<Message> m = decodeMessage(f);
    if (!m) {
      if (f.type == static_cast<std::uint8_t>(MessageType::kError)) {
        // A malformed ERROR is logged, never answered (no error loops, section 4).
        emitLog("malformed ERROR from the controller: " + m.error().message, true);
        if (phase_ == Phase::kHandshake)
          lose("malformed ERROR from the controller in the handshake");
        continue;
      }
      onFrameError(FrameError{m.error().code, m.error().message, 0, false}, f.sequence, now);
      continue;
    }
    if (phase_ == Phase::kHandshake)
      handleHandshake(m.value(), now);
    else
      handle(m.value(), f.sequence, now);
  }
}

void ClientSession::onFrameError(const FrameError& e, std::uint32_t requestSeq, TimePoint now) {
  const std::string text = "studio: " + e.message;
  if (!established() || e.fatal) {
    sendError(e.code, true, kNoRequest, text);
    lose("protocol error from the controller: " + e.message);
    return;
  }
  emitLog("protocol error from the controller: " + e.message, true);
  if (budget_.record(now)) {
    sendError(ErrorCode::kTooManyErrors, true, kNoRequest,
              "studio: " + std::to_string(ErrorBudget::kMaxErrors) + " errors within " +
                  std::to_string(ErrorBudget::kWindow.count()) + " s");
    lose("too many protocol errors from the controller");
    return;
  }
  sendError(e.code, false, requestSeq, text);
}

void ClientSession::handleHandshake(Message& m, TimePoint now) {
  if (const auto* ch = std::get_if<AuthChallenge>(&m)) {
    if (config_.secret.empty()) {
      Bye b;
      b.text = "no shared secret configured for this controller";
      send(b);
      lose("the controller requires a shared secret: enter it and connect again", true);
      return;
    }
    if (challenged_) {
      sendError(ErrorCode::kUnexpectedMessage, true, kNoRequest,
                "studio: expected WELCOME, got a second AUTH_CHALLENGE");
      lose("the controller sent a second AUTH_CHALLENGE");
      return;
    }
    serverNonce_ = ch->serverNonce;
    challenged_ = true;
    AuthResponse r;
    r.clientNonce = clientNonce_;
    r.mac = clientMac(bytesOf(config_.secret), serverNonce_, clientNonce_, config_.clientName);
    send(r);
    return;
  }
  if (const auto* w = std::get_if<Welcome>(&m)) {
    if (w->protocolVersion != kProtocolVersion) {
      sendError(ErrorCode::kUnsupportedVersion, true, kNoRequest,
                "expected protocol version 1, got " + std::to_string(w->protocolVersion));
      lose("the controller speaks protocol version " + std::to_string(w->protocolVersion) +
               ", the studio 1",
           true);
      return;
    }
    if (!config_.secret.empty()) {
      const bool proven =
          challenged_ && w->serverProof &&
          macEqual(*w->serverProof, serverProof(bytesOf(config_.secret), serverNonce_, clientNonce_,
                                                config_.clientName));
      if (!proven) {
        sendError(ErrorCode::kAuthFailed, true, kNoRequest,
                  "studio: the server's proof is missing or wrong");
        lose("the controller could not prove it holds the secret (impostor?)", true);
        return;
      }
    }
    onWelcome(*w, now);
    return;
  }
  if (const auto* e = std::get_if<ErrorMessage>(&m)) {
    switch (e->code) {
      case ErrorCode::kAuthFailed:
        lose("the controller refused the secret: " + e->text, true);
        return;
      case ErrorCode::kUnsupportedVersion:
        lose("protocol version refused: " + e->text, true);
        return;
      case ErrorCode::kBusy:
        lose("the controller refused the connection (BUSY): " + e->text);
        return;
      default:
        lose("refused: " + e->text + " (" + std::string(errorCodeName(e->code)) + ")");
        return;
    }
  }
  if (const auto* b = std::get_if<Bye>(&m)) {
    lose("the controller said BYE: " + b->text);
    return;
  }
  sendError(ErrorCode::kUnexpectedMessage, true, kNoRequest,
            "studio: expected AUTH_CHALLENGE, WELCOME or ERROR, got " + typeName(messageTypeOf(m)));
  lose("unexpected " + typeName(messageTypeOf(m)) + " in the handshake");
}

void ClientSession::onWelcome(const Welcome& w, TimePoint now) {
  welcome_ = w;
  phase_ = Phase::kEstablished;
  phaseStart_ = now;
  state_ = w.state;
  reason_.reset();
  stateCycle_ = 0;
  rolesSupported_ = w.protocolMinor >= 1 && std::find(w.capabilities.begin(), w.capabilities.end(),
                                                      "control") != w.capabilities.end();
  role_ = w.role;
  held_ = role_ == SessionRole::kController;
  holder_ = held_ ? w.sessionId : 0;
  events_.push_back(client_event::Established{w});
  sendHeartbeat(now);
  requestParams(now);
  if (config_.decimation > 0) subscribe(config_.decimation, now);
  nextProbe_ = now + kProbePeriod;
  probeSeq_ = sendTracked(GetState{}, MessageType::kGetState, now);
}

void ClientSession::handle(Message& m, std::uint32_t seq, TimePoint now) {
  if (const auto* hb = std::get_if<Heartbeat>(&m)) {
    peerSentNs_ = hb->sentNs;
    return;
  }
  if (auto* t = std::get_if<Telemetry>(&m)) {
    auto gap = gap_.observe(*t);
    if (gap && gap->backwards)
      emitLog("telemetry went backwards: row " + std::to_string(gap->received) + " came, " +
                  std::to_string(gap->expected) + " was due",
              true);
    events_.push_back(client_event::TelemetryRows{std::move(*t), gap});
    return;
  }
  if (const auto* s = std::get_if<State>(&m)) {
    onState(*s, now);
    return;
  }
  if (const auto* c = std::get_if<ControlState>(&m)) {
    onControlState(*c);
    return;
  }
  if (const auto* a = std::get_if<ParamsAccepted>(&m)) {
    onParamsAccepted(*a, now);
    return;
  }
  if (const auto* r = std::get_if<ParamsRejected>(&m)) {
    onParamsRejected(*r);
    return;
  }
  if (auto* p = std::get_if<Params>(&m)) {
    pending_.erase(p->requestSeq);
    onParams(std::move(*p));
    return;
  }
  if (const auto* s = std::get_if<Subscribed>(&m)) {
    pending_.erase(s->requestSeq);
    const client_event::Subscribed done{s->decimation, gap_.rowsReceived(), gap_.rowsLost()};
    gap_.reset();
    decimation_ = s->decimation;
    events_.push_back(done);
    return;
  }
  if (const auto* e = std::get_if<ErrorMessage>(&m)) {
    onError(*e);
    return;
  }
  if (const auto* b = std::get_if<Bye>(&m)) {
    lose("the controller said BYE" + (b->text.empty() ? std::string() : ": " + b->text));
    return;
  }
  // A valid message that a server must not send (HELLO, SET_PARAMS, ...): non-fatal, counted.
  onFrameError(
      FrameError{ErrorCode::kUnexpectedMessage,
                 "unexpected " + typeName(messageTypeOf(m)) + " from the server", 0, false},
      seq, now);
}

void ClientSession::onState(const State& s, TimePoint now) {
  auto it = pending_.find(s.requestSeq);
  if (it != pending_.end()) {
    if (probeSeq_ && *probeSeq_ == s.requestSeq) {
      rtts_.push_back(std::chrono::duration<double, std::milli>(now - it->second.sent).count());
      if (rtts_.size() > kRttWindow) rtts_.pop_front();
      probeSeq_.reset();
    }
    pending_.erase(it);
  }
  if (s.reason == StateReason::kReport && state_ && *state_ != s.state) {
    // A change we did not see (a lost STATE): the old reason and cycle no longer hold.
    reason_.reset();
    stateCycle_ = s.cycle;
  }
  state_ = s.state;
  if (s.reason != StateReason::kReport) {
    reason_ = s.reason;
    stateCycle_ = s.cycle;
  }
  events_.push_back(client_event::StateChanged{s});
}

void ClientSession::onParamsAccepted(const ParamsAccepted& a, TimePoint now) {
  pending_.erase(a.requestSeq);
  if (!uploadSeq_ || *uploadSeq_ != a.requestSeq) return;
  uploadSeq_.reset();
  uploadOutcome_.hash = a.hash;
  uploadOutcome_.appliedCycle = a.appliedCycle;
  if (a.hash != uploadHash_) {
    UploadOutcome o = uploadOutcome_;
    o.message = "the controller accepted a different set: hash " + shortHash(a.hash) + ", sent " +
                shortHash(uploadHash_);
    finishUpload(std::move(o));
    requestParams(now);  // what does it run, then?
    return;
  }
  verifySeq_ = sendTracked(GetParams{}, MessageType::kGetParams, now);
}

void ClientSession::onParamsRejected(const ParamsRejected& r) {
  pending_.erase(r.requestSeq);
  if (!uploadSeq_ || *uploadSeq_ != r.requestSeq) return;
  uploadSeq_.reset();
  UploadOutcome o;
  o.violations = r.violations;
  o.message = "the controller refused the set (" + std::to_string(r.violations.size()) +
              (r.violations.size() == 1 ? " violation)" : " violations)");
  finishUpload(std::move(o));
}

void ClientSession::onParams(Params p) {
  const bool verifying = verifySeq_ && *verifySeq_ == p.requestSeq;
  if (verifying) verifySeq_.reset();
  const bool selfConsistent = sha256Hex(p.json) == p.hash;
  if (!selfConsistent)
    emitLog("the controller's PARAMS text does not match its hash " + shortHash(p.hash), true);
  ctlJson_ = p.json;
  ctlHash_ = p.hash;
  const std::string hash = p.hash;
  std::string json = verifying ? p.json : std::string();
  events_.push_back(client_event::ParamsChanged{std::move(p), selfConsistent});
  if (!verifying) return;
  UploadOutcome o = uploadOutcome_;
  if (!selfConsistent || hash != uploadHash_) {
    o.message =
        "read back a different set: hash " + shortHash(hash) + ", sent " + shortHash(uploadHash_);
  } else {
    std::optional<std::string> diff;
    try {
      diff = firstDifference(nlohmann::json::parse(uploadJson_), nlohmann::json::parse(json));
    } catch (const std::exception& ex) {
      diff = std::string("(not JSON: ") + ex.what() + ")";
    }
    if (diff) {
      o.message = "read back with the same hash but different values (first: " + *diff + ")";
    } else {
      o.ok = true;
      o.message = "in force from cycle " + std::to_string(o.appliedCycle) + ", hash " +
                  shortHash(hash) + ", read back identical";
    }
  }
  finishUpload(std::move(o));
}

void ClientSession::finishUpload(UploadOutcome o) {
  uploadSeq_.reset();
  verifySeq_.reset();
  std::string line = o.message;
  for (std::size_t i = 0; i < o.violations.size(); ++i) {
    const auto& v = o.violations[i];
    line += (i == 0 ? ": " : "; ") + (v.field.empty() ? v.message : v.field + ": " + v.message);
  }
  emitLog(std::move(line), !o.ok);
  events_.push_back(client_event::UploadFinished{std::move(o)});
}

void ClientSession::onError(const ErrorMessage& e) {
  auto it = pending_.find(e.requestSeq);
  if (it != pending_.end()) {
    const Pending pd = it->second;
    const MessageType type = pd.type;
    pending_.erase(it);
    if (type == MessageType::kControl) {
      if (takeInFlight_ && *takeInFlight_ == e.requestSeq) takeInFlight_.reset();
      if (pd.action == ControlAction::kTake) {
        // Someone else holds it; the text names the session ("session 2 (...) holds control").
        held_ = true;
        const auto at = e.text.find("session ");
        if (at != std::string::npos) {
          std::uint32_t id = 0;
          std::size_t i = at + 8;
          while (i < e.text.size() && e.text[i] >= '0' && e.text[i] <= '9' && id < 100000000)
            id = id * 10 + static_cast<std::uint32_t>(e.text[i++] - '0');
          if (i > at + 8) holder_ = id;
        }
        controlRefusals_[e.requestSeq] = e.text;
        while (controlRefusals_.size() > 8) controlRefusals_.erase(controlRefusals_.begin());
      }
      emitLog(e.text, true);
      events_.push_back(client_event::ControlRefused{pd.action, e.text});
    } else if ((uploadSeq_ && *uploadSeq_ == e.requestSeq) ||
               (verifySeq_ && *verifySeq_ == e.requestSeq)) {
      UploadOutcome o;
      o.message = type == MessageType::kSetParams ? refusalText(pd, e) : "upload failed: " + e.text;
      finishUpload(std::move(o));
    } else if (type == MessageType::kArm || type == MessageType::kStart ||
               type == MessageType::kStop || type == MessageType::kResetFault ||
               type == MessageType::kDisarm) {
      const std::string text = refusalText(pd, e);
      emitLog(text, true);
      events_.push_back(client_event::CommandRefused{type, text});
    } else {
      if (probeSeq_ && *probeSeq_ == e.requestSeq) probeSeq_.reset();
      emitLog("controller error: " + e.text, true);
    }
  } else {
    emitLog("controller error " + std::string(errorCodeName(e.code)) + ": " + e.text, true);
  }
  if (e.fatal) lose("the controller closed the link: " + e.text);
}

// ---------------------------------------------------------------- statistics

double ClientSession::rttLastMs() const {
  return rtts_.empty() ? std::numeric_limits<double>::quiet_NaN() : rtts_.back();
}
double ClientSession::rttMinMs() const {
  return rtts_.empty() ? std::numeric_limits<double>::quiet_NaN()
                       : *std::min_element(rtts_.begin(), rtts_.end());
}
double ClientSession::rttMaxMs() const {
  return rtts_.empty() ? std::numeric_limits<double>::quiet_NaN()
                       : *std::max_element(rtts_.begin(), rtts_.end());
}
double ClientSession::rttMedianMs() const {
  if (rtts_.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v(rtts_.begin(), rtts_.end());
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace fivebar::link
