// ClientSession against scripted server byte streams: the time is an input, nothing waits.
#include "core/link/client_session.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "core/common/sha256.hpp"
#include "core/link/canonical_json.hpp"
#include "core/link/challenge_response.hpp"

namespace fivebar::link {
namespace {

using namespace std::chrono_literals;
using TimePoint = ClientSession::TimePoint;
namespace ev = client_event;

const TimePoint t0 = TimePoint{} + 1000s;

/// The server's side of the script: encodes its frames with its own sequence numbers and
/// decodes what the client sent.
struct Script {
  std::uint32_t seq = 0;
  FrameDecoder decoder;

  Bytes frame(const Message& m) { return encodeMessage(m, seq++); }

  std::vector<std::pair<std::uint32_t, Message>> last;

  /// The client's frames since the last call (valid until the next call).
  const std::vector<std::pair<std::uint32_t, Message>>& sent(ClientSession& c) {
    decoder.feed(c.takeOutput());
    std::vector<std::pair<std::uint32_t, Message>>& out = last;
    out.clear();
    while (auto e = decoder.next()) {
      const Frame* f = std::get_if<Frame>(&*e);
      EXPECT_NE(f, nullptr) << "the client sent a bad frame";
      if (!f) continue;
      auto m = decodeMessage(*f);
      EXPECT_TRUE(m.ok()) << m.error().message;
      if (m) out.emplace_back(f->sequence, m.value());
    }
    return out;
  }
};

template <typename T>
const T* find(const std::vector<std::pair<std::uint32_t, Message>>& frames,
              std::uint32_t* seq = nullptr) {
  for (const auto& [s, m] : frames)
    if (const T* t = std::get_if<T>(&m)) {
      if (seq) *seq = s;
      return t;
    }
  return nullptr;
}

template <typename T>
int count(const std::vector<std::pair<std::uint32_t, Message>>& frames) {
  int n = 0;
  for (const auto& f : frames) n += std::holds_alternative<T>(f.second) ? 1 : 0;
  return n;
}

template <typename T>
std::optional<T> findEvent(const std::vector<ClientEvent>& events) {
  for (const auto& e : events)
    if (const T* t = std::get_if<T>(&e)) return *t;
  return std::nullopt;
}

Welcome welcome() {
  Welcome w;
  w.serverName = "scripted-controller";
  w.robot.id = "script-01";
  w.robot.plant = "simulated";
  w.capabilities = {"params", "telemetry", "arm"};
  w.sampleTime = 0.00025;
  w.traceColumns = {"t", "x"};
  w.traceUnits = {"s", "m"};
  w.heartbeatPeriodMs = 100;
  w.watchdogTimeoutMs = 500;
  w.paramsHash = std::string(64, 'a');
  return w;
}

const std::string kSecret = "0123456789abcdef0123456789abcdef";

/// A session taken through HELLO and WELCOME; its first requests are read off.
struct Established {
  ClientConfig config;
  Script server;
  std::unique_ptr<ClientSession> client;
  std::uint32_t getParamsSeq = 0, subscribeSeq = 0, probeSeq = 0;

  explicit Established(ClientConfig c = {}) : config(std::move(c)) {
    client = std::make_unique<ClientSession>(config);
    client->start(t0);
    server.sent(*client);
    client->receive(server.frame(welcome()), t0);
    const auto first = server.sent(*client);
    EXPECT_NE(find<Heartbeat>(first), nullptr);
    EXPECT_NE(find<GetParams>(first, &getParamsSeq), nullptr);
    EXPECT_NE(find<GetState>(first, &probeSeq), nullptr);
    if (config.decimation > 0) {
      EXPECT_NE(find<Subscribe>(first, &subscribeSeq), nullptr);
    }
    EXPECT_TRUE(findEvent<ev::Established>(client->takeEvents()).has_value());
  }
};

TEST(ClientSession, HandshakeWithoutSecret) {
  ClientConfig cfg;
  cfg.heartbeatPeriodMs = 50;
  cfg.watchdogTimeoutMs = 300;
  ClientSession c(cfg);
  Script s;
  c.start(t0);
  const auto hello = s.sent(c);
  ASSERT_EQ(hello.size(), 1u);
  const Hello* h = find<Hello>(hello);
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(hello.front().first, 0u) << "the first frame has sequence 0";
  EXPECT_EQ(h->clientName, "fivebar-studio 0.1.0");
  EXPECT_EQ(h->heartbeatPeriodMs, 50u);
  EXPECT_EQ(h->watchdogTimeoutMs, 300u);
  EXPECT_EQ(h->protocolMinor, 2) << "the studio speaks protocol 1.2";
  EXPECT_EQ(c.phase(), ClientSession::Phase::kHandshake);

  c.receive(s.frame(welcome()), t0 + 2ms);
  EXPECT_EQ(c.phase(), ClientSession::Phase::kEstablished);
  const auto events = c.takeEvents();
  const auto e = findEvent<ev::Established>(events);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->welcome.serverName, "scripted-controller");
  const auto after = s.sent(c);
  // Heartbeat at once, the active set read, telemetry subscribed, the RTT probed.
  EXPECT_EQ(count<Heartbeat>(after), 1);
  EXPECT_EQ(count<GetParams>(after), 1);
  const Subscribe* sub = find<Subscribe>(after);
  ASSERT_NE(sub, nullptr);
  EXPECT_EQ(sub->decimation, 4);
  EXPECT_EQ(count<GetState>(after), 1);
  // Sequence numbers count frames: 1, 2, 3, 4 after HELLO's 0.
  std::uint32_t expect = 1;
  for (const auto& [seq, m] : after) EXPECT_EQ(seq, expect++);
}

TEST(ClientSession, HandshakeWithSecretChecksTheServersProof) {
  ClientConfig cfg;
  cfg.secret = kSecret;
  ClientSession c(cfg);
  Script s;
  c.start(t0);
  s.sent(c);
  AuthChallenge ch;
  for (std::size_t i = 0; i < ch.serverNonce.size(); ++i)
    ch.serverNonce[i] = static_cast<std::uint8_t>(i * 7 + 1);
  c.receive(s.frame(ch), t0 + 1ms);
  const auto resp = s.sent(c);
  const AuthResponse* r = find<AuthResponse>(resp);
  ASSERT_NE(r, nullptr);
  const ByteView secret(reinterpret_cast<const std::uint8_t*>(kSecret.data()), kSecret.size());
  // The MAC is the one the server computes from both nonces and the name.
  EXPECT_EQ(r->mac, clientMac(secret, ch.serverNonce, r->clientNonce, cfg.clientName));
  EXPECT_TRUE(c.takeEvents().empty());

  Welcome w = welcome();
  w.serverProof = serverProof(secret, ch.serverNonce, r->clientNonce, cfg.clientName);
  c.receive(s.frame(w), t0 + 2ms);
  EXPECT_EQ(c.phase(), ClientSession::Phase::kEstablished);
  EXPECT_TRUE(findEvent<ev::Established>(c.takeEvents()).has_value());
}

TEST(ClientSession, AWrongOrMissingProofIsRefusedForGood) {
  for (const bool missing : {false, true}) {
    ClientConfig cfg;
    cfg.secret = kSecret;
    ClientSession c(cfg);
    Script s;
    c.start(t0);
    s.sent(c);
    AuthChallenge ch;
    ch.serverNonce.fill(3);
    c.receive(s.frame(ch), t0 + 1ms);
    const AuthResponse r = *find<AuthResponse>(s.sent(c));
    Welcome w = welcome();
    if (!missing) {
      const std::string other = "another secret of 32 bytes ......";
      w.serverProof =
          serverProof(ByteView(reinterpret_cast<const std::uint8_t*>(other.data()), other.size()),
                      ch.serverNonce, r.clientNonce, cfg.clientName);
    }
    c.receive(s.frame(w), t0 + 2ms);
    EXPECT_EQ(c.phase(), ClientSession::Phase::kClosed) << missing;
    const auto events = c.takeEvents();
    EXPECT_FALSE(findEvent<ev::Established>(events).has_value());
    const auto closed = findEvent<ev::Closed>(events);
    ASSERT_TRUE(closed.has_value());
    EXPECT_TRUE(closed->final) << "an impostor is not reconnected to";
    EXPECT_NE(closed->why.find("could not prove"), std::string::npos) << closed->why;
    const ErrorMessage* e = find<ErrorMessage>(s.sent(c));
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(e->code, ErrorCode::kAuthFailed);
    EXPECT_TRUE(e->fatal);
  }
}

TEST(ClientSession, ASecretUnder16BytesIsRefusedBeforeAnythingIsSent) {
  ClientConfig cfg;
  cfg.secret = "short";
  const auto why = checkClientConfig(cfg);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(*why, "secret: expected at least 16 bytes, got 5");
  ClientSession c(cfg);
  c.start(t0);
  EXPECT_FALSE(c.hasOutput()) << "no HELLO";
  const auto closed = findEvent<ev::Closed>(c.takeEvents());
  ASSERT_TRUE(closed.has_value());
  EXPECT_TRUE(closed->final);
  cfg.secret = std::string(16, 'x');
  EXPECT_FALSE(checkClientConfig(cfg).has_value());
}

TEST(ClientSession, AChallengeWithoutASecretIsLeftWithBye) {
  ClientSession c(ClientConfig{});
  Script s;
  c.start(t0);
  s.sent(c);
  c.receive(s.frame(AuthChallenge{}), t0 + 1ms);
  EXPECT_NE(find<Bye>(s.sent(c)), nullptr);
  const auto closed = findEvent<ev::Closed>(c.takeEvents());
  ASSERT_TRUE(closed.has_value());
  EXPECT_TRUE(closed->final);
  EXPECT_NE(closed->why.find("requires a shared secret"), std::string::npos);
}

TEST(ClientSession, BusyIsShownWithTheServersText) {
  ClientSession c(ClientConfig{});
  Script s;
  c.start(t0);
  s.sent(c);
  ErrorMessage e;
  e.code = ErrorCode::kBusy;
  e.fatal = true;
  e.text = "connection limit 2 reached";
  c.receive(s.frame(e), t0 + 1ms);
  const auto closed = findEvent<ev::Closed>(c.takeEvents());
  ASSERT_TRUE(closed.has_value());
  EXPECT_FALSE(closed->final) << "a place may free up: try again";
  EXPECT_EQ(closed->why,
            "the controller refused the connection (BUSY): connection limit 2 reached");
  EXPECT_FALSE(c.hasOutput()) << "an ERROR is never answered";
}

TEST(ClientSession, NoWelcomeWithin5sClosesTheHandshake) {
  ClientSession c(ClientConfig{});
  c.start(t0);
  c.tick(t0 + 4900ms);
  EXPECT_EQ(c.phase(), ClientSession::Phase::kHandshake);
  c.tick(t0 + 5001ms);
  const auto closed = findEvent<ev::Closed>(c.takeEvents());
  ASSERT_TRUE(closed.has_value());
  EXPECT_EQ(closed->why, "no WELCOME within 5 s");
}

TEST(ClientSession, HeartbeatsAndTheWatchdogFollowTheTimeGiven) {
  Established e;
  ClientSession& c = *e.client;
  // Heartbeats every 100 ms (WELCOME's period), the server's restart the watchdog.
  int beats = 0;
  for (int ms = 10; ms <= 1000; ms += 10) {
    const TimePoint now = t0 + std::chrono::milliseconds(ms);
    if (ms % 200 == 0) {
      Heartbeat hb;
      hb.sentNs = static_cast<std::uint64_t>(ms) * 1000000;
      c.receive(e.server.frame(hb), now);
    }
    if (ms == 50) {  // the first requests are answered
      State st;
      st.requestSeq = e.probeSeq;
      st.reason = StateReason::kReport;
      c.receive(e.server.frame(st), now);
      Params p;
      p.requestSeq = e.getParamsSeq;
      p.json = R"({"a":1})";
      p.hash = sha256Hex(p.json);
      c.receive(e.server.frame(p), now);
      Subscribed sd;
      sd.requestSeq = e.subscribeSeq;
      sd.decimation = 4;
      sd.rowsPerFrame = 64;
      sd.columnCount = 2;
      c.receive(e.server.frame(sd), now);
    }
    c.tick(now);
    const auto frames = e.server.sent(c);
    beats += count<Heartbeat>(frames);
    // The RTT probe goes out every second: answer it at once.
    std::uint32_t probe = 0;
    if (find<GetState>(frames, &probe)) {
      State st;
      st.requestSeq = probe;
      st.reason = StateReason::kReport;
      c.receive(e.server.frame(st), now);
    }
  }
  EXPECT_EQ(beats, 10);
  EXPECT_EQ(c.phase(), ClientSession::Phase::kEstablished);
  // The last frame from the server came at 1000 ms: silence to 1500 ms is still within 500 ms.
  c.tick(t0 + 1500ms);
  EXPECT_EQ(c.phase(), ClientSession::Phase::kEstablished);
  c.tick(t0 + 1501ms);
  EXPECT_EQ(c.phase(), ClientSession::Phase::kClosed);
  const auto closed = findEvent<ev::Closed>(c.takeEvents());
  ASSERT_TRUE(closed.has_value());
  EXPECT_NE(closed->why.find("within 500 ms (watchdog)"), std::string::npos) << closed->why;
  const ErrorMessage* err = find<ErrorMessage>(e.server.sent(c));
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(err->code, ErrorCode::kWatchdogTimeout);
  EXPECT_TRUE(err->fatal);
}

TEST(ClientSession, TheRoundTripIsTimedFromTheTimeGiven) {
  Established e;
  ClientSession& c = *e.client;
  EXPECT_TRUE(std::isnan(c.rttLastMs()));
  State st;
  st.requestSeq = e.probeSeq;
  st.reason = StateReason::kReport;
  c.receive(e.server.frame(st), t0 + 3ms);
  EXPECT_DOUBLE_EQ(c.rttLastMs(), 3.0);
  // The next probe a second later (the server's heartbeats keep the link alive), answered
  // after 7 ms.
  for (int ms = 100; ms <= 1000; ms += 100) {
    c.receive(e.server.frame(Heartbeat{}), t0 + std::chrono::milliseconds(ms));
    if (ms < 1000) c.tick(t0 + std::chrono::milliseconds(ms));
  }
  e.server.sent(c);
  c.tick(t0 + 1000ms);
  std::uint32_t probe = 0;
  ASSERT_NE(find<GetState>(e.server.sent(c), &probe), nullptr);
  st.requestSeq = probe;
  c.receive(e.server.frame(st), t0 + 1007ms);
  EXPECT_DOUBLE_EQ(c.rttLastMs(), 7.0);
  EXPECT_DOUBLE_EQ(c.rttMinMs(), 3.0);
  EXPECT_DOUBLE_EQ(c.rttMaxMs(), 7.0);
  EXPECT_EQ(c.rttSamples(), 2u);
}

TEST(ClientSession, AMissingAnswerAfter2sIsALinkFailure) {
  Established e;
  ClientSession& c = *e.client;
  // Heartbeats keep coming, but GET_PARAMS is never answered.
  for (int ms = 100; ms <= 2000; ms += 100) {
    c.receive(e.server.frame(Heartbeat{}), t0 + std::chrono::milliseconds(ms));
    c.tick(t0 + std::chrono::milliseconds(ms));
  }
  EXPECT_EQ(c.phase(), ClientSession::Phase::kEstablished);
  c.receive(e.server.frame(Heartbeat{}), t0 + 2001ms);
  c.tick(t0 + 2001ms);
  const auto closed = findEvent<ev::Closed>(c.takeEvents());
  ASSERT_TRUE(closed.has_value());
  EXPECT_NE(closed->why.find("no answer to"), std::string::npos) << closed->why;
}

struct Upload : Established {
  std::string json = R"({"b": [1, 2.5, "x"], "a": {"d": 0.00025, "c": true}})";
  std::string hash = parameterSetHash(json).value();
  std::string canonical = canonicalJson(json).value();
  std::uint32_t setSeq = 0;
  Upload() {
    EXPECT_TRUE(client->upload(json, t0 + 10ms));
    const auto f = server.sent(*client);
    const SetParams* sp = find<SetParams>(f, &setSeq);
    EXPECT_NE(sp, nullptr);
    if (sp) {
      EXPECT_EQ(sp->json, json);
    }
    EXPECT_TRUE(client->uploading());
    client->takeEvents();
  }
  void accept(const std::string& withHash) {
    ParamsAccepted a;
    a.requestSeq = setSeq;
    a.appliedCycle = 4242;
    a.hash = withHash;
    client->receive(server.frame(a), t0 + 20ms);
  }
  std::optional<UploadOutcome> outcome() {
    for (auto& e : client->takeEvents())
      if (auto* u = std::get_if<ev::UploadFinished>(&e)) return u->outcome;
    return std::nullopt;
  }
};

TEST(ClientSession, AnUploadIsConfirmedByTheAcceptedHashAndTheReadBack) {
  Upload u;
  EXPECT_FALSE(u.client->upload(u.json, t0 + 11ms)) << "one upload at a time";
  EXPECT_EQ(u.client->lastRefusal(), "upload: the previous upload is not confirmed yet");
  u.accept(u.hash);
  std::uint32_t getSeq = 0;
  ASSERT_NE(find<GetParams>(u.server.sent(*u.client), &getSeq), nullptr) << "read back";
  EXPECT_FALSE(u.outcome().has_value()) << "not confirmed before the read-back";
  Params p;
  p.requestSeq = getSeq;
  p.json = u.canonical;
  p.hash = sha256Hex(p.json);
  u.client->receive(u.server.frame(p), t0 + 30ms);
  const auto o = u.outcome();
  ASSERT_TRUE(o.has_value());
  EXPECT_TRUE(o->ok) << o->message;
  EXPECT_EQ(o->hash, u.hash);
  EXPECT_EQ(o->appliedCycle, 4242u);
  EXPECT_NE(o->message.find("read back identical"), std::string::npos);
  EXPECT_EQ(u.client->controllerParamsHash(), u.hash);
  EXPECT_FALSE(u.client->uploading());
}

TEST(ClientSession, AnAcceptedHashOtherThanTheSetsIsDetected) {
  Upload u;
  u.accept(std::string(64, 'b'));
  const auto o = u.outcome();
  ASSERT_TRUE(o.has_value());
  EXPECT_FALSE(o->ok);
  EXPECT_NE(o->message.find("accepted a different set"), std::string::npos) << o->message;
  EXPECT_NE(find<GetParams>(u.server.sent(*u.client)), nullptr) << "what does it run, then?";
}

TEST(ClientSession, AReadBackOtherThanTheSentSetIsDetected) {
  Upload u;
  u.accept(u.hash);
  std::uint32_t getSeq = 0;
  ASSERT_NE(find<GetParams>(u.server.sent(*u.client), &getSeq), nullptr);
  // The controller reports the accepted hash, but its text is another set (and so its hash).
  Params p;
  p.requestSeq = getSeq;
  p.json = R"({"a":{"c":true,"d":0.0005},"b":[1,2.5,"x"]})";
  p.hash = sha256Hex(p.json);
  u.client->receive(u.server.frame(p), t0 + 30ms);
  auto o = u.outcome();
  ASSERT_TRUE(o.has_value());
  EXPECT_FALSE(o->ok);
  EXPECT_NE(o->message.find("read back a different set"), std::string::npos) << o->message;

  // A PARAMS whose text does not match its own hash (the hash claimed equal): detected too.
  Upload v;
  v.accept(v.hash);
  ASSERT_NE(find<GetParams>(v.server.sent(*v.client), &getSeq), nullptr);
  p.requestSeq = getSeq;
  p.hash = v.hash;
  v.client->receive(v.server.frame(p), t0 + 30ms);
  o = v.outcome();
  ASSERT_TRUE(o.has_value());
  EXPECT_FALSE(o->ok);
}

TEST(ClientSession, ARejectedSetListsItsViolations) {
  Upload u;
  ParamsRejected r;
  r.requestSeq = u.setSeq;
  r.violations.push_back(
      {"controller.D", "[0.5, 0.8]", "0.95", "expected D in [0.5, 0.8], got 0.95"});
  r.violations.push_back({"scenario.file", "empty", "\"x.json\"", "expected no file, got x.json"});
  u.client->receive(u.server.frame(r), t0 + 20ms);
  const auto o = u.outcome();
  ASSERT_TRUE(o.has_value());
  EXPECT_FALSE(o->ok);
  ASSERT_EQ(o->violations.size(), 2u);
  EXPECT_EQ(o->violations[1].field, "scenario.file");
  EXPECT_EQ(o->message, "the controller refused the set (2 violations)");
}

TEST(ClientSession, A12ClientTakesThe21ColumnsOfA11Server) {
  // The studio speaks 1.2; a 1.1 controller answers with its minor and the 21 columns of
  // version 1 (no sdot): the session is established and its 21-column rows come through.
  ClientSession c(ClientConfig{});
  Script s;
  c.start(t0);
  ASSERT_EQ(find<Hello>(s.sent(c))->protocolMinor, 2);
  Welcome w = welcome();
  w.protocolMinor = 1;
  w.sessionId = 1;
  w.role = SessionRole::kObserver;
  w.maxSessions = 8;
  w.traceColumns.assign(kTraceColumns.begin(), kTraceColumns.begin() + kTraceColumnsV1);
  w.traceUnits.assign(kTraceColumnsV1, "1");
  c.receive(s.frame(w), t0);
  EXPECT_TRUE(findEvent<ev::Established>(c.takeEvents()).has_value());
  std::uint32_t subscribeSeq = 0;
  ASSERT_NE(find<Subscribe>(s.sent(c), &subscribeSeq), nullptr);
  c.receive(s.frame(Subscribed{subscribeSeq, 4, 1, 21}), t0 + 1ms);
  Telemetry t;
  t.columnCount = 21;
  t.rowCount = 1;
  t.values.assign(21, 0.25);
  c.receive(s.frame(t), t0 + 2ms);
  const auto rows = findEvent<ev::TelemetryRows>(c.takeEvents());
  ASSERT_TRUE(rows.has_value());
  EXPECT_EQ(rows->frame.columnCount, 21);
  EXPECT_EQ(c.telemetry().rowsReceived(), 1u);
}

TEST(ClientSession, LostTelemetryRowsAreCounted) {
  Established e;
  ClientSession& c = *e.client;
  Subscribed sd;
  sd.requestSeq = e.subscribeSeq;
  sd.decimation = 4;
  sd.rowsPerFrame = 10;
  sd.columnCount = 2;
  c.receive(e.server.frame(sd), t0 + 1ms);
  EXPECT_EQ(c.decimationInForce(), 4);
  auto frame = [](std::uint64_t first, std::uint16_t rows) {
    Telemetry t;
    t.firstRowSeq = first;
    t.columnCount = 2;
    t.rowCount = rows;
    t.values.assign(static_cast<std::size_t>(rows) * 2, 0.5);
    return t;
  };
  c.receive(e.server.frame(frame(0, 10)), t0 + 2ms);
  c.receive(e.server.frame(frame(10, 10)), t0 + 3ms);
  c.receive(e.server.frame(frame(27, 10)), t0 + 4ms);  // 20..26 lost
  c.receive(e.server.frame(frame(37, 3)), t0 + 5ms);
  EXPECT_EQ(c.telemetry().rowsReceived(), 33u);
  EXPECT_EQ(c.telemetry().rowsLost(), 7u);
  EXPECT_EQ(c.telemetry().gaps(), 1u);
  int frames = 0;
  std::optional<TelemetryGap> gap;
  for (const auto& ev : c.takeEvents())
    if (const auto* t = std::get_if<ev::TelemetryRows>(&ev)) {
      ++frames;
      if (t->gap) gap = t->gap;
    }
  EXPECT_EQ(frames, 4);
  ASSERT_TRUE(gap.has_value());
  EXPECT_EQ(gap->expected, 20u);
  EXPECT_EQ(gap->lost, 7u);
  // A new SUBSCRIBED restarts the row sequence and the counters.
  c.receive(e.server.frame(sd), t0 + 6ms);
  c.receive(e.server.frame(frame(0, 5)), t0 + 7ms);
  EXPECT_EQ(c.telemetry().rowsLost(), 0u);
  EXPECT_EQ(c.telemetry().rowsReceived(), 5u);
}

TEST(ClientSession, ARefusedCommandIsReportedWithTheServersText) {
  Established e;
  ClientSession& c = *e.client;
  ASSERT_TRUE(c.command(MessageType::kStart, t0 + 1ms));
  std::uint32_t seq = 0;
  ASSERT_NE(find<Start>(e.server.sent(c), &seq), nullptr);
  ErrorMessage err;
  err.code = ErrorCode::kCommandRefused;
  err.requestSeq = seq;
  err.text = "START refused: expected state armed, got idle";
  c.receive(e.server.frame(err), t0 + 2ms);
  const auto events = c.takeEvents();
  const auto r = findEvent<ev::CommandRefused>(events);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->command, MessageType::kStart);
  EXPECT_EQ(r->text, err.text);
  EXPECT_EQ(c.phase(), ClientSession::Phase::kEstablished);
  EXPECT_FALSE(c.hasOutput()) << "an ERROR is never answered";
  EXPECT_EQ(c.recentErrors(), 0u) << "a refusal is not a protocol error";
}

TEST(ClientSession, TheFifthProtocolErrorWithin10sCloses) {
  Established e;
  ClientSession& c = *e.client;
  Bytes bad = e.server.frame(Heartbeat{});
  bad[16] ^= 0xff;  // CRC
  for (int i = 0; i < 4; ++i) {
    c.receive(bad, t0 + std::chrono::seconds(2 * i));
    EXPECT_EQ(c.phase(), ClientSession::Phase::kEstablished) << i;
    const ErrorMessage* err = find<ErrorMessage>(e.server.sent(c));
    ASSERT_NE(err, nullptr);
    EXPECT_EQ(err->code, ErrorCode::kBadChecksum);
    EXPECT_FALSE(err->fatal);
    c.receive(e.server.frame(Heartbeat{}), t0 + std::chrono::seconds(2 * i));  // resynchronise
  }
  c.receive(bad, t0 + 9s);
  EXPECT_EQ(c.phase(), ClientSession::Phase::kClosed);
  const ErrorMessage* err = find<ErrorMessage>(e.server.sent(c));
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(err->code, ErrorCode::kTooManyErrors);
  EXPECT_TRUE(err->fatal);
}

TEST(ClientSession, ByeFromTheServerClosesAndByeFromTheClientIsSent) {
  {
    Established e;
    Bye b;
    b.text = "shutting down";
    e.client->receive(e.server.frame(b), t0 + 1ms);
    const auto closed = findEvent<ev::Closed>(e.client->takeEvents());
    ASSERT_TRUE(closed.has_value());
    EXPECT_EQ(closed->why, "the controller said BYE: shutting down");
  }
  {
    Established e;
    e.client->close("studio closed");
    const Bye* b = find<Bye>(e.server.sent(*e.client));
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(b->text, "studio closed");
    EXPECT_EQ(e.client->phase(), ClientSession::Phase::kClosed);
  }
}

Welcome welcome11(std::uint32_t sessionId) {
  Welcome w = welcome();
  w.protocolMinor = 1;
  w.sessionId = sessionId;
  w.role = SessionRole::kObserver;
  w.maxSessions = 8;
  w.capabilities.push_back("control");
  return w;
}

/// A 1.1 session: WELCOME as session 2, an observer.
struct Established11 : Established {
  Established11() : Established(noTelemetry()) {}
  static ClientConfig noTelemetry() {
    ClientConfig c;
    c.decimation = 0;
    return c;
  }
};

struct Roles : ::testing::Test {
  Script server;
  ClientSession client{[] {
    ClientConfig c;
    c.decimation = 0;
    return c;
  }()};
  void SetUp() override {
    client.start(t0);
    server.sent(client);
    client.receive(server.frame(welcome11(2)), t0);
    server.sent(client);
    client.takeEvents();
  }
};

TEST_F(Roles, AnObserversArmTakesControlFirstAndIsGranted) {
  EXPECT_TRUE(client.rolesSupported());
  EXPECT_FALSE(client.inControl());
  EXPECT_EQ(client.sessionId(), 2u);
  const std::size_t before = client.requestsInFlight();
  ASSERT_TRUE(client.command(MessageType::kArm, t0 + 1ms));
  const auto f = server.sent(client);
  ASSERT_EQ(f.size(), 2u);
  const Control* c = std::get_if<Control>(&f[0].second);
  ASSERT_NE(c, nullptr) << "CONTROL goes first";
  EXPECT_EQ(c->action, ControlAction::kTake);
  EXPECT_TRUE(std::holds_alternative<Arm>(f[1].second));
  ControlState cs;
  cs.requestSeq = f[0].first;
  cs.role = SessionRole::kController;
  cs.held = true;
  cs.holderSessionId = 2;
  client.receive(server.frame(cs), t0 + 2ms);
  EXPECT_TRUE(client.inControl());
  EXPECT_TRUE(findEvent<ev::RoleChanged>(client.takeEvents()).has_value());
  // In control: the next START goes alone.
  ASSERT_TRUE(client.command(MessageType::kStart, t0 + 3ms));
  const auto g = server.sent(client);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<Start>(g[0].second));
  EXPECT_EQ(client.requestsInFlight(), before + 2) << "ARM and START";
}

TEST_F(Roles, ARefusedControlNamesTheHolderInTheCommandsRefusal) {
  ASSERT_TRUE(client.command(MessageType::kStart, t0 + 1ms));
  const auto f = server.sent(client);
  ASSERT_EQ(f.size(), 2u);
  ErrorMessage refused;
  refused.code = ErrorCode::kCommandRefused;
  refused.requestSeq = f[0].first;
  refused.text = "CONTROL refused: session 1 (fivebar-studio 0.1.0) holds control";
  client.receive(server.frame(refused), t0 + 2ms);
  ErrorMessage observer;
  observer.code = ErrorCode::kCommandRefused;
  observer.requestSeq = f[1].first;
  observer.text = "START refused: this session is an observer (send CONTROL to take control)";
  client.receive(server.frame(observer), t0 + 3ms);
  const auto events = client.takeEvents();
  const auto cr = findEvent<ev::ControlRefused>(events);
  ASSERT_TRUE(cr.has_value());
  EXPECT_EQ(cr->text, refused.text);
  const auto r = findEvent<ev::CommandRefused>(events);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->command, MessageType::kStart);
  EXPECT_EQ(r->text, "START refused: session 1 (fivebar-studio 0.1.0) holds control");
  EXPECT_FALSE(client.inControl());
  EXPECT_TRUE(client.controlHeld());
  EXPECT_EQ(client.holderSessionId(), 1u);
  EXPECT_EQ(client.phase(), ClientSession::Phase::kEstablished);
  EXPECT_EQ(client.recentErrors(), 0u);
  EXPECT_FALSE(client.hasOutput());
}

TEST_F(Roles, AnObserversUploadRefusedSaysWhoHoldsControl) {
  ASSERT_TRUE(client.upload(R"({"a":1})", t0 + 1ms));
  const auto f = server.sent(client);
  ASSERT_EQ(f.size(), 2u);
  ASSERT_TRUE(std::holds_alternative<Control>(f[0].second));
  ASSERT_TRUE(std::holds_alternative<SetParams>(f[1].second));
  ErrorMessage refused;
  refused.code = ErrorCode::kCommandRefused;
  refused.requestSeq = f[0].first;
  refused.text = "CONTROL refused: session 7 (other) holds control";
  client.receive(server.frame(refused), t0 + 2ms);
  refused.requestSeq = f[1].first;
  refused.text = "SET_PARAMS refused: this session is an observer (send CONTROL to take control)";
  client.receive(server.frame(refused), t0 + 3ms);
  std::optional<UploadOutcome> o;
  for (auto& e : client.takeEvents())
    if (auto* u = std::get_if<ev::UploadFinished>(&e)) o = u->outcome;
  ASSERT_TRUE(o.has_value());
  EXPECT_FALSE(o->ok);
  EXPECT_EQ(o->message, "upload refused: session 7 (other) holds control");
  EXPECT_FALSE(client.uploading());
}

TEST_F(Roles, StopAndDisarmNeverTakeControl) {
  for (const MessageType m : {MessageType::kStop, MessageType::kDisarm}) {
    ASSERT_TRUE(client.command(m, t0 + 1ms));
    const auto f = server.sent(client);
    ASSERT_EQ(f.size(), 1u) << messageTypeName(m);
    EXPECT_EQ(count<Control>(f), 0);
  }
}

TEST_F(Roles, AnotherSessionTakingOrReleasingIsFollowed) {
  ControlState cs;  // unsolicited: session 5 took control
  cs.held = true;
  cs.holderSessionId = 5;
  client.receive(server.frame(cs), t0 + 1ms);
  EXPECT_TRUE(client.controlHeld());
  EXPECT_EQ(client.holderSessionId(), 5u);
  EXPECT_TRUE(findEvent<ev::RoleChanged>(client.takeEvents()).has_value());
  cs.held = false;
  cs.holderSessionId = 0;
  client.receive(server.frame(cs), t0 + 2ms);
  EXPECT_FALSE(client.controlHeld());
  // Release when in control, and its refusal while running.
  ASSERT_TRUE(client.takeControl(t0 + 3ms));
  auto f = server.sent(client);
  cs.requestSeq = f[0].first;
  cs.role = SessionRole::kController;
  cs.held = true;
  cs.holderSessionId = 2;
  client.receive(server.frame(cs), t0 + 4ms);
  ASSERT_TRUE(client.inControl());
  ASSERT_TRUE(client.releaseControl(t0 + 5ms));
  f = server.sent(client);
  const Control* c = std::get_if<Control>(&f[0].second);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->action, ControlAction::kRelease);
  ErrorMessage refused;
  refused.code = ErrorCode::kCommandRefused;
  refused.requestSeq = f[0].first;
  refused.text = "CONTROL release refused: state running; STOP or DISARM first";
  client.receive(server.frame(refused), t0 + 6ms);
  const auto cr = findEvent<ev::ControlRefused>(client.takeEvents());
  ASSERT_TRUE(cr.has_value());
  EXPECT_EQ(cr->action, ControlAction::kRelease);
  EXPECT_TRUE(client.inControl()) << "still in control";
}

TEST(ClientSession, A10ServerHasNoRolesAndGetsNoControl) {
  Established e(Established11::noTelemetry());
  ClientSession& c = *e.client;
  EXPECT_FALSE(c.rolesSupported());
  ASSERT_TRUE(c.command(MessageType::kArm, t0 + 1ms));
  const auto f = e.server.sent(c);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<Arm>(f[0].second));
  EXPECT_FALSE(c.takeControl(t0 + 2ms));
  EXPECT_NE(c.lastRefusal().find("protocol 1.0"), std::string::npos) << c.lastRefusal();
}

}  // namespace
}  // namespace fivebar::link
