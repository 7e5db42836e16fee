// ServerSession and ServerCore without sockets: bytes and times in, frames and events out.

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "core/common/utf8.hpp"
#include "core/link/challenge_response.hpp"
#include "core/link/server_session.hpp"

namespace fivebar::link {
namespace {

using namespace std::chrono_literals;

const SessionTime t0 = SessionTime{} + 1000s;

/// A client of a ServerCore: sends messages into its session, decodes what the session wrote.
class Peer {
 public:
  Peer(ServerCore& core, SessionTime now) : core_(core) {
    auto id = core.accept(now);
    if (!id) throw std::runtime_error("accept refused");
    id_ = *id;
  }
  SessionId id() const { return id_; }
  ServerSession& session() { return *core_.session(id_); }

  std::uint32_t send(const Message& m, SessionTime now) {
    const std::uint32_t seq = seq_++;
    core_.receive(id_, encodeMessage(m, seq), now);
    return seq;
  }
  void sendRaw(const Bytes& bytes, SessionTime now) { core_.receive(id_, bytes, now); }

  /// Every message the session has written since the last call.
  std::vector<Message> received() {
    ServerSession* s = core_.session(id_);
    if (s) {
      const ByteView out = s->output();
      decoder_.feed(out);
      s->consumeOutput(out.size());
    }
    std::vector<Message> messages;
    while (auto ev = decoder_.next()) {
      const Frame* f = std::get_if<Frame>(&*ev);
      if (!f) throw std::runtime_error("the server wrote a bad frame");
      Decoded<Message> d = decodeMessage(*f);
      if (!d)
        throw std::runtime_error("the server wrote an undecodable frame: " + d.error().message);
      messages.push_back(std::move(d).value());
    }
    return messages;
  }
  /// The only message of type M among those received now (fails the test otherwise).
  template <typename M>
  M only() {
    std::vector<M> found;
    for (const Message& m : received()) {
      if (const auto* x = std::get_if<M>(&m)) found.push_back(*x);
    }
    EXPECT_EQ(found.size(), 1u);
    if (found.empty()) return M{};
    return found.front();
  }

  /// HELLO and AUTH_RESPONSE with the right MAC.
  Welcome authenticate(SessionTime now, const Bytes& secret, const std::string& name = "peer") {
    Hello h;
    h.clientName = name;
    h.protocolMinor = 1;
    send(h, now);
    const AuthChallenge ch = only<AuthChallenge>();
    AuthResponse r;
    r.clientNonce = randomNonce();
    r.mac = clientMac(secret, ch.serverNonce, r.clientNonce, name);
    send(r, now);
    return only<Welcome>();
  }

  Welcome handshake(SessionTime now, std::uint16_t minor = 1, const std::string& name = "peer") {
    Hello h;
    h.clientName = name;
    h.protocolMinor = minor;
    send(h, now);
    return only<Welcome>();
  }

 private:
  ServerCore& core_;
  SessionId id_ = 0;
  std::uint32_t seq_ = 0;
  FrameDecoder decoder_;
};

ServerConfig config() {
  ServerConfig c = ServerConfig::withEngineColumns();
  c.maxSessions = 3;
  return c;
}

std::vector<ServerEvent> events(ServerCore& core) {
  std::vector<ServerEvent> all;
  while (auto e = core.nextEvent()) all.push_back(std::move(*e));
  return all;
}

template <typename E>
std::vector<E> eventsOf(ServerCore& core) {
  std::vector<E> found;
  for (ServerEvent& e : events(core)) {
    if (auto* x = std::get_if<E>(&e)) found.push_back(*x);
  }
  return found;
}

TEST(LinkServerSession, HandshakeWithoutSecretAnnouncesTheRole) {
  ServerCore core(config());
  core.setActiveParams(std::string(64, 'b'), "{}");
  Peer a(core, t0);
  EXPECT_EQ(a.session().phase(), SessionPhase::kHandshake);
  EXPECT_TRUE(a.received().empty());  // nothing before HELLO
  const Welcome w = a.handshake(t0, 1, "studio");
  EXPECT_EQ(a.session().phase(), SessionPhase::kEstablished);
  EXPECT_EQ(w.protocolMinor, 1);
  EXPECT_EQ(w.sessionId, 1u);
  EXPECT_EQ(w.role, SessionRole::kObserver);
  EXPECT_EQ(w.maxSessions, 3u);
  EXPECT_EQ(w.paramsHash, std::string(64, 'b'));
  EXPECT_FALSE(w.serverProof.has_value());
  EXPECT_NE(std::find(w.capabilities.begin(), w.capabilities.end(), "control"),
            w.capabilities.end());
  // A 1.0 client gets a 1.0 WELCOME.
  Peer old(core, t0);
  const Welcome w0 = old.handshake(t0, 0);
  EXPECT_EQ(w0.protocolMinor, 0);
  EXPECT_EQ(w0.sessionId, 0u);
  EXPECT_EQ(old.session().minor(), 0);
  // The first heartbeat goes out with the first tick of the established phase.
  core.tick(t0 + 1ms);
  EXPECT_EQ(a.only<Heartbeat>().sentNs,
            static_cast<std::uint64_t>(
                std::chrono::duration_cast<std::chrono::nanoseconds>((t0 + 1ms).time_since_epoch())
                    .count()));
}

TEST(LinkServerSession, HandshakeWithSecretProvesBothEnds) {
  ServerConfig c = config();
  const std::string secret = "0123456789abcdef0123456789abcdef";
  c.secret = Bytes(secret.begin(), secret.end());
  ServerCore core(c);
  Peer a(core, t0);
  Hello h;
  h.clientName = "right";
  h.protocolMinor = 1;
  a.send(h, t0);
  const AuthChallenge ch = a.only<AuthChallenge>();
  EXPECT_EQ(a.session().phase(), SessionPhase::kAuthenticating);
  AuthResponse r;
  r.clientNonce = randomNonce();
  r.mac = clientMac(asBytes(secret), ch.serverNonce, r.clientNonce, "right");
  a.send(r, t0 + 10ms);
  const Welcome w = a.only<Welcome>();
  ASSERT_TRUE(w.serverProof.has_value());
  EXPECT_TRUE(macEqual(*w.serverProof,
                       serverProof(asBytes(secret), ch.serverNonce, r.clientNonce, "right")));
  EXPECT_EQ(a.session().phase(), SessionPhase::kEstablished);
}

TEST(LinkServerSession, WrongSecretIsAnsweredNotBeforeOneSecondOfInputTime) {
  ServerConfig c = config();
  const std::string secret = "0123456789abcdef0123456789abcdef";
  c.secret = Bytes(secret.begin(), secret.end());
  ServerCore core(c);
  Peer a(core, t0);
  Hello h;
  h.clientName = "wrong";
  a.send(h, t0);
  const AuthChallenge ch = a.only<AuthChallenge>();
  AuthResponse r;
  r.clientNonce = randomNonce();
  r.mac = clientMac(asBytes(std::string("fedcba9876543210fedcba9876543210")), ch.serverNonce,
                    r.clientNonce, "wrong");
  const SessionTime sent = t0 + 200ms;
  const std::uint32_t seq = a.send(r, sent);
  EXPECT_TRUE(a.received().empty());
  EXPECT_EQ(a.session().phase(), SessionPhase::kAuthFailing);
  // More input changes nothing and is not answered.
  a.send(Heartbeat{1, 0}, sent + 500ms);
  core.tick(sent + 999ms);
  EXPECT_TRUE(a.received().empty());
  EXPECT_FALSE(a.session().finished());
  ASSERT_TRUE(core.nextDeadline().has_value());
  EXPECT_EQ(*core.nextDeadline(), sent + 1000ms);
  core.tick(sent + 1000ms);
  const ErrorMessage e = a.only<ErrorMessage>();
  EXPECT_EQ(e.code, ErrorCode::kAuthFailed);
  EXPECT_TRUE(e.fatal);
  EXPECT_EQ(e.requestSeq, seq);
  EXPECT_TRUE(a.session().finished());
}

TEST(LinkServerSession, InvalidUtf8HelloIsAnsweredWithValidUtf8AndEndsTheSession) {
  ServerConfig c = config();
  c.secret = Bytes(32, 7);
  ServerCore core(c);
  Peer a(core, t0);
  Peer b(core, t0);
  EXPECT_TRUE(b.authenticate(t0, *c.secret).serverProof.has_value());
  ASSERT_NO_THROW(a.sendRaw(encodeFrame(MessageType::kHello, 0, Bytes{0xFF}), t0));
  const ErrorMessage e = a.only<ErrorMessage>();
  EXPECT_EQ(e.code, ErrorCode::kBadPayload);
  EXPECT_TRUE(e.fatal);
  EXPECT_TRUE(isValidUtf8(e.text));
  EXPECT_FALSE(e.text.empty());
  EXPECT_TRUE(a.session().finished());
  // The other session is untouched.
  EXPECT_EQ(b.session().phase(), SessionPhase::kEstablished);
  // Invalid UTF-8 in a SET_PARAMS text after WELCOME: handed over unparsed; the parser's
  // message (quoting the bad byte) comes back as a non-fatal, valid UTF-8 ERROR that counts in
  // the error budget.
  b.send(Control{ControlAction::kTake}, t0 + 1ms);
  b.received();
  events(core);
  const std::string bad = "{\"format\":\"\xff\"}";
  b.sendRaw(encodeFrame(MessageType::kSetParams, 2, asBytes(bad)), t0 + 1ms);
  const auto uploads = eventsOf<server_event::Upload>(core);
  ASSERT_EQ(uploads.size(), 1u);
  EXPECT_EQ(uploads[0].json, bad);
  core.uploadBadPayload(b.id(), 2, "SET_PARAMS payload: syntax error near '\xff'");
  const ErrorMessage e2 = b.only<ErrorMessage>();
  EXPECT_EQ(e2.code, ErrorCode::kBadPayload);
  EXPECT_FALSE(e2.fatal);
  EXPECT_EQ(e2.requestSeq, 2u);
  EXPECT_TRUE(isValidUtf8(e2.text));
  EXPECT_EQ(b.session().recentErrors(), 1u);
  EXPECT_FALSE(b.session().hasOutstandingRequest());
}

TEST(LinkServerSession, ObserverIsRefusedStartButMayStop) {
  ServerCore core(config());
  Peer a(core, t0);
  a.handshake(t0);
  events(core);
  for (const Message& m : std::vector<Message>{Start{}, Arm{}, ResetFault{}, SetParams{"{}"}}) {
    const std::uint32_t seq = a.send(m, t0 + 1ms);
    const ErrorMessage e = a.only<ErrorMessage>();
    EXPECT_EQ(e.code, ErrorCode::kCommandRefused);
    EXPECT_FALSE(e.fatal);
    EXPECT_EQ(e.requestSeq, seq);
    EXPECT_EQ(e.text, std::string(messageTypeName(messageTypeOf(m))) +
                          " refused: this session is an observer (send CONTROL to take control)");
  }
  EXPECT_TRUE(eventsOf<server_event::Command>(core).empty());
  // COMMAND_REFUSED does not count in the error budget.
  for (int i = 0; i < 10; ++i) a.send(Start{}, t0 + 2ms);
  EXPECT_EQ(a.session().phase(), SessionPhase::kEstablished);
  EXPECT_EQ(a.session().recentErrors(), 0u);
  a.received();
  // The emergency STOP goes to the loop, logged with who sent it.
  const std::uint32_t stop = a.send(Stop{}, t0 + 3ms);
  std::vector<ServerEvent> ev = events(core);
  bool commanded = false, logged = false;
  for (const ServerEvent& e : ev) {
    if (const auto* c = std::get_if<server_event::Command>(&e)) {
      commanded = c->command == MessageType::kStop && c->requestSeq == stop && c->session == a.id();
    }
    if (const auto* l = std::get_if<server_event::Log>(&e)) {
      logged =
          logged || l->text.find("STOP from session 1 (peer), an observer") != std::string::npos;
    }
  }
  EXPECT_TRUE(commanded);
  EXPECT_TRUE(logged);
  core.stateChanged(
      State{stop, ControllerState::kArmed, ControllerState::kRunning, StateReason::kCommanded, 77},
      a.id());
  EXPECT_EQ(a.only<State>().requestSeq, stop);
}

TEST(LinkServerSession, ControlIsTakenReleasedAndRefused) {
  ServerCore core(config());
  Peer a(core, t0), b(core, t0), old(core, t0);
  a.handshake(t0, 1, "alpha");
  b.handshake(t0, 1, "beta");
  old.handshake(t0, 0, "legacy");
  std::uint32_t seq = a.send(Control{ControlAction::kTake}, t0 + 1ms);
  EXPECT_EQ(a.only<ControlState>(), (ControlState{seq, SessionRole::kController, true, 1}));
  EXPECT_EQ(b.only<ControlState>(), (ControlState{kNoRequest, SessionRole::kObserver, true, 1}));
  EXPECT_TRUE(old.received().empty());  // a 1.0 session is not told
  EXPECT_EQ(core.controlHolder(), a.id());
  EXPECT_EQ(a.session().role(), SessionRole::kController);
  // Taking it again is idempotent.
  seq = a.send(Control{ControlAction::kTake}, t0 + 2ms);
  EXPECT_EQ(a.only<ControlState>(), (ControlState{seq, SessionRole::kController, true, 1}));
  EXPECT_TRUE(b.received().empty());
  // Another session is refused, naming the holder.
  seq = b.send(Control{ControlAction::kTake}, t0 + 3ms);
  ErrorMessage e = b.only<ErrorMessage>();
  EXPECT_EQ(e.code, ErrorCode::kCommandRefused);
  EXPECT_EQ(e.requestSeq, seq);
  EXPECT_EQ(e.text, "CONTROL refused: session 1 (alpha) holds control");
  // A 1.0 session cannot take control.
  old.send(Control{ControlAction::kTake}, t0 + 3ms);
  EXPECT_EQ(old.only<ErrorMessage>().code, ErrorCode::kCommandRefused);
  // The holder may upload; the upload is handed to the caller.
  events(core);
  seq = a.send(SetParams{R"({"a":1})"}, t0 + 4ms);
  auto uploads = eventsOf<server_event::Upload>(core);
  ASSERT_EQ(uploads.size(), 1u);
  EXPECT_EQ(uploads[0].json, R"({"a":1})");
  core.uploadAccepted(a.id(), seq, 900, std::string(64, 'c'), R"({"a":1})");
  EXPECT_EQ(a.only<ParamsAccepted>(), (ParamsAccepted{seq, 900, std::string(64, 'c')}));
  EXPECT_EQ(b.only<Params>(), (Params{kNoRequest, std::string(64, 'c'), R"({"a":1})"}));
  // Release while armed is refused.
  core.setController(ControllerState::kRunning, 10);
  seq = a.send(Control{ControlAction::kRelease}, t0 + 5ms);
  e = a.only<ErrorMessage>();
  EXPECT_EQ(e.text, "CONTROL release refused: state running; STOP or DISARM first");
  EXPECT_EQ(core.controlHolder(), a.id());
  core.setController(ControllerState::kIdle, 11);
  seq = a.send(Control{ControlAction::kRelease}, t0 + 6ms);
  EXPECT_EQ(a.only<ControlState>(), (ControlState{seq, SessionRole::kObserver, false, 0}));
  EXPECT_EQ(b.only<ControlState>(), (ControlState{kNoRequest, SessionRole::kObserver, false, 0}));
  EXPECT_EQ(core.controlHolder(), 0u);
  // Now the other one may take it.
  seq = b.send(Control{ControlAction::kTake}, t0 + 7ms);
  EXPECT_EQ(b.only<ControlState>(), (ControlState{seq, SessionRole::kController, true, 2}));
}

TEST(LinkServerSession, LosingTheControllingSessionReleasesControl) {
  ServerCore core(config());
  Peer a(core, t0), b(core, t0);
  a.handshake(t0);
  b.handshake(t0);
  a.send(Control{ControlAction::kTake}, t0);
  b.received();
  events(core);
  // a goes silent: the watchdog (500 ms) ends it; b keeps heartbeating.
  for (int i = 1; i <= 6; ++i) {
    b.send(Heartbeat{1, 0}, t0 + i * 100ms);
    core.tick(t0 + i * 100ms + 1ms);
  }
  EXPECT_EQ(a.session().phase(), SessionPhase::kClosing);
  const auto lost = eventsOf<server_event::ControlLost>(core);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].session, a.id());
  EXPECT_EQ(lost[0].reason, StateReason::kWatchdogTimeout);
  EXPECT_EQ(core.controlHolder(), 0u);
  std::vector<ControlState> cs;
  for (const Message& m : b.received()) {
    if (const auto* x = std::get_if<ControlState>(&m)) cs.push_back(*x);
  }
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_FALSE(cs[0].held);
  EXPECT_EQ(b.session().phase(), SessionPhase::kEstablished);
  // A BYE of the holder is reported with its reason.
  b.send(Control{ControlAction::kTake}, t0 + 700ms);
  b.send(Bye{}, t0 + 701ms);
  const auto bye = eventsOf<server_event::ControlLost>(core);
  ASSERT_EQ(bye.size(), 1u);
  EXPECT_EQ(bye[0].reason, StateReason::kClientBye);
}

TEST(LinkErrorBudget, TheWindowIsHalfOpenAtItsEdge) {
  // Errors at 0, 1, 2, 3 s: a fifth at exactly 10 s finds the first one outside the window.
  ErrorBudget budget;
  const auto at = [](std::chrono::milliseconds ms) {
    return ErrorBudget::Clock::time_point{} + ms;
  };
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(budget.record(at(1000ms * i)));
  EXPECT_FALSE(budget.record(at(10000ms)));
  EXPECT_EQ(budget.recent(), 4u);
  ErrorBudget edge;
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(edge.record(at(1000ms * i)));
  EXPECT_TRUE(edge.record(at(9999ms)));
}

TEST(LinkServerSession, ErrorBudgetAtTheWindowsEdge) {
  auto run = [](std::chrono::milliseconds fifth) {
    ServerCore core(config());
    Peer a(core, t0);
    a.handshake(t0);
    const Bytes junk{1, 2, 3};
    auto bad = [&](SessionTime now) {
      a.sendRaw(encodeFrame(MessageType::kGetState, 9, junk), now);
      core.tick(now);
    };
    // Heartbeats every 100 ms keep the watchdog quiet between the errors.
    SessionTime cur = t0;
    auto until = [&](SessionTime target) {
      while (cur + 100ms <= target) {
        cur += 100ms;
        a.send(Heartbeat{1, 0}, cur);
        core.tick(cur);
      }
      cur = target;
    };
    for (int i = 0; i < 4; ++i) {
      until(t0 + i * 1000ms);
      bad(cur);
    }
    until(t0 + fifth);
    a.received();
    bad(cur);
    std::vector<ErrorMessage> errors;
    for (const Message& m : a.received()) {
      if (const auto* e = std::get_if<ErrorMessage>(&m)) errors.push_back(*e);
    }
    EXPECT_EQ(errors.size(), 1u);
    return errors.empty() ? ErrorMessage{} : errors.front();
  };
  const ErrorMessage inside = run(9999ms);
  EXPECT_EQ(inside.code, ErrorCode::kTooManyErrors);
  EXPECT_TRUE(inside.fatal);
  EXPECT_EQ(inside.text.rfind("5 errors within 10 s; last: GET_STATE payload", 0), 0u)
      << inside.text;
  const ErrorMessage edge = run(10000ms);
  EXPECT_EQ(edge.code, ErrorCode::kBadPayload);
  EXPECT_FALSE(edge.fatal);
}

TEST(LinkServerSession, RequestsAreAnsweredInOrderAndHeartbeatsServedMeanwhile) {
  ServerCore core(config());
  core.setController(ControllerState::kIdle, 5);
  Peer a(core, t0);
  a.handshake(t0);
  a.send(Control{ControlAction::kTake}, t0);
  a.received();
  events(core);
  const std::uint32_t up = a.send(SetParams{R"({"x":2})"}, t0 + 1ms);
  const std::uint32_t get = a.send(GetState{}, t0 + 2ms);
  ASSERT_EQ(eventsOf<server_event::Upload>(core).size(), 1u);
  EXPECT_EQ(a.session().queuedRequests(), 1u);
  // Two seconds of validation: the heartbeats keep the session alive, nothing is answered.
  for (int k = 1; k <= 20; ++k) {
    a.send(Heartbeat{1, 0}, t0 + k * 100ms);
    core.tick(t0 + k * 100ms + 1ms);
  }
  for (const Message& m : a.received()) EXPECT_TRUE(std::holds_alternative<Heartbeat>(m));
  EXPECT_EQ(a.session().phase(), SessionPhase::kEstablished);
  core.uploadRejected(a.id(), up, {{"scenario.file", "empty", "\"/etc/passwd\"", "no files"}});
  const std::vector<Message> answers = a.received();
  ASSERT_EQ(answers.size(), 2u);
  EXPECT_EQ(std::get<ParamsRejected>(answers[0]).requestSeq, up);
  EXPECT_EQ(std::get<State>(answers[1]).requestSeq, get);
  EXPECT_EQ(std::get<State>(answers[1]).cycle, 5u);
}

TEST(LinkServerSession, ConnectionLimitAnswersBusyAfterHello) {
  ServerConfig c = config();
  c.maxSessions = 1;
  c.maxRefusing = 1;
  ServerCore core(c);
  Peer a(core, t0);
  a.handshake(t0);
  Peer b(core, t0 + 1ms);
  EXPECT_FALSE(core.accept(t0 + 1ms).has_value());  // the one waiting for BUSY is enough
  Hello h;
  h.clientName = "second";
  b.send(h, t0 + 2ms);
  const ErrorMessage e = b.only<ErrorMessage>();
  EXPECT_EQ(e.code, ErrorCode::kBusy);
  EXPECT_TRUE(e.fatal);
  EXPECT_EQ(e.text, "connection limit 1 reached");
  EXPECT_TRUE(b.session().finished());
  core.remove(b.id());
  // Without HELLO the answer comes at the deadline.
  Peer quiet(core, t0 + 10ms);
  a.send(Heartbeat{1, 0}, t0 + 10ms + c.busyDeadline - 1ms);
  core.tick(t0 + 10ms + c.busyDeadline - 1ms);
  EXPECT_TRUE(quiet.received().empty());
  core.tick(t0 + 10ms + c.busyDeadline);
  EXPECT_EQ(quiet.only<ErrorMessage>().code, ErrorCode::kBusy);
  EXPECT_EQ(a.session().phase(), SessionPhase::kEstablished);
}

TEST(LinkServerSession, TelemetryIsBatchedAndDroppedWhenTheClientLags) {
  ServerConfig c = config();
  c.maxTelemetryBacklog = 4000;
  ServerCore core(c);
  core.setController(ControllerState::kRunning, 99);
  Peer a(core, t0);
  a.handshake(t0);
  a.send(Subscribe{2, 3}, t0);
  EXPECT_EQ(a.only<Subscribed>(), (Subscribed{1, 2, 3, 21}));
  std::vector<double> row(21, 0.5);
  for (std::uint64_t cycle = 100; cycle < 112; ++cycle) core.telemetryRow(cycle, row, t0);
  std::vector<Telemetry> frames;
  for (const Message& m : a.received()) {
    if (const auto* t = std::get_if<Telemetry>(&m)) frames.push_back(*t);
  }
  ASSERT_EQ(frames.size(), 2u);  // rows 0..5 of cycles 100, 102, ..., 110
  EXPECT_EQ(frames[0].firstRowSeq, 0u);
  EXPECT_EQ(frames[1].firstRowSeq, 3u);
  // Output not written by the caller: beyond the backlog bound the rows are lost.
  for (std::uint64_t cycle = 112; cycle < 200; ++cycle) core.telemetryRow(cycle, row, t0);
  EXPECT_LE(a.session().output().size(), 4000u + 21 * 8 * 3 + 40);
}

TEST(LinkServerSession, TheSdotColumnGoesToSessionsOfMinorVersion2Only) {
  // 1.0 and 1.1 clients see the 21 columns of version 1 as before (WELCOME, SUBSCRIBED,
  // TELEMETRY); a 1.2 client gets the trailing `sdot` too.
  ServerCore core(config());
  core.setController(ControllerState::kRunning, 99);
  std::vector<double> row(kTraceColumns.size());
  for (std::size_t i = 0; i < row.size(); ++i) row[i] = static_cast<double>(i) + 0.5;
  for (const std::uint16_t minor : {0, 1, 2}) {
    SCOPED_TRACE("protocol 1." + std::to_string(minor));
    const std::size_t n = minor >= 2 ? 22 : 21;
    Peer p(core, t0);
    const Welcome w = p.handshake(t0, minor);
    ASSERT_EQ(w.traceColumns.size(), n);
    EXPECT_EQ(w.traceUnits.size(), n);
    EXPECT_EQ(w.traceColumns.back(), minor >= 2 ? "sdot" : "k");
    EXPECT_EQ(w.traceUnits.back(), "1");
    p.send(Subscribe{1, 1}, t0);
    EXPECT_EQ(p.only<Subscribed>().columnCount, n);
    core.telemetryRow(100, row, t0);
    const Telemetry t = p.only<Telemetry>();
    ASSERT_EQ(t.columnCount, n);
    ASSERT_EQ(t.rowCount, 1);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(t.row(0)[i], row[i]) << w.traceColumns[i];
  }
}

TEST(LinkServerSession, ArbitraryBytesNeverThrowAndGarbageBeforeHelloIsFatal) {
  ServerCore core(config());
  Peer a(core, t0);
  const std::string http = "GET / HTTP/1.1\r\n";
  ASSERT_NO_THROW(a.sendRaw(Bytes(http.begin(), http.end()), t0));
  const ErrorMessage e = a.only<ErrorMessage>();
  EXPECT_EQ(e.code, ErrorCode::kBadMagic);
  EXPECT_TRUE(e.fatal);
  EXPECT_TRUE(a.session().finished());
  core.transportClosed(a.id(), t0);
  core.remove(a.id());
  EXPECT_EQ(core.activeSessions(), 0u);
}

TEST(LinkServerSession, AClientThatDoesNotReadIsDropped) {
  ServerConfig c = config();
  c.maxOutputBacklog = 64 * 1024;
  ServerCore core(c);
  core.setActiveParams(std::string(64, 'a'), "{\"big\":\"" + std::string(4000, 'x') + "\"}");
  Peer a(core, t0);
  a.handshake(t0);
  for (int i = 0; i < 100 && a.session().phase() == SessionPhase::kEstablished; ++i) {
    a.send(GetParams{}, t0 + 1ms);
  }
  EXPECT_EQ(a.session().phase(), SessionPhase::kClosed);
  EXPECT_TRUE(a.session().finished());
  // A closing session whose peer does not read its last frames is given up after the deadline.
  Peer b(core, t0);
  b.sendRaw(Bytes{'x', 'y', 'z', 'w'}, t0);
  EXPECT_EQ(b.session().phase(), SessionPhase::kClosing);
  EXPECT_FALSE(b.session().finished());
  core.tick(t0 + 1ms + c.closingDeadline);  // closing began at the latest time seen, t0 + 1 ms
  EXPECT_TRUE(b.session().finished());
}

}  // namespace
}  // namespace fivebar::link

namespace fivebar {
namespace {

TEST(Utf8, InvalidSequencesAreReplacedAndTheLengthBounded) {
  EXPECT_EQ(toValidUtf8("plain"), "plain");
  EXPECT_EQ(toValidUtf8("\xff"), "\xEF\xBF\xBD");
  EXPECT_EQ(toValidUtf8("a\xc3(b"), "a\xEF\xBF\xBD(b");        // truncated sequence
  EXPECT_EQ(toValidUtf8("\xc0\xaf!"), "\xEF\xBF\xBD!");        // overlong '/'
  EXPECT_EQ(toValidUtf8("\xed\xa0\x80x"), "\xEF\xBF\xBDx");    // surrogate
  EXPECT_EQ(toValidUtf8("\xf4\x90\x80\x80"), "\xEF\xBF\xBD");  // above U+10FFFF
  EXPECT_EQ(toValidUtf8("caf\xc3\xa9 ok", 4), "caf");          // no character split
  EXPECT_EQ(toValidUtf8("caf\xc3\xa9 ok", 5), "caf\xc3\xa9");
  EXPECT_EQ(toValidUtf8("\xff\xff", 4), "\xEF\xBF\xBD");
  const std::string mixed = toValidUtf8(std::string("\x80\xbf\xfe\xc3\xa9", 5));
  EXPECT_TRUE(isValidUtf8(mixed));
  EXPECT_EQ(mixed, "\xEF\xBF\xBD\xEF\xBF\xBD\xc3\xa9");
}

}  // namespace
}  // namespace fivebar
