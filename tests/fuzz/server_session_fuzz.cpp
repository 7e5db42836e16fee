// libFuzzer target: link::ServerCore driven by arbitrary byte streams, timings and answers
// (input layout: server_session_input.hpp). Crashes, sanitizer reports, escaping exceptions and
// broken invariants abort the run:
//  - no exception leaves ServerCore;
//  - every byte a session writes decodes as frames of valid server messages (texts valid UTF-8);
//  - a session's phase only changes as legalPhaseChange allows;
//  - at most one session holds control, and it is established;
//  - the sessions counted against the limit never exceed it.

#include <cstdio>
#include <cstdlib>
#include <deque>
#include <exception>
#include <map>
#include <optional>

#include "core/common/utf8.hpp"
#include "core/link/challenge_response.hpp"
#include "core/link/server_session.hpp"
#include "tests/fuzz/server_session_input.hpp"

namespace {

using namespace fivebar::link;
using fivebar::link::fuzz::SessionMessage;
using fivebar::link::fuzz::SessionOp;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "server_session_fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

const fivebar::Bytes kSecret(32, 0x5A);

struct Client {
  SessionId id = 0;
  std::uint32_t seq = 0;
  FrameDecoder decoder;
  std::optional<Nonce> challenge;
  std::string name = "fuzz";
  SessionPhase phase = SessionPhase::kHandshake;
};

class Harness {
 public:
  explicit Harness(std::uint8_t flags) : core_(makeConfig(flags)) {}

  void step(SessionOp op, std::uint8_t arg, fivebar::ByteView body, std::uint16_t length) {
    switch (op) {
      case SessionOp::kAccept:
        if (clients_.size() < 16) {
          if (auto id = core_.accept(now_)) {
            Client c;
            c.id = *id;
            clients_.push_back(std::move(c));
          }
        }
        break;
      case SessionOp::kBytes:
        if (Client* c = client(arg)) core_.receive(c->id, body, now_);
        break;
      case SessionOp::kTime:
        now_ += std::chrono::milliseconds(length);
        core_.tick(now_);
        break;
      case SessionOp::kClose:
        if (Client* c = client(arg)) core_.transportClosed(c->id, now_);
        break;
      case SessionOp::kAnswer:
        answer(arg);
        break;
      case SessionOp::kState:
        core_.setController(static_cast<ControllerState>(arg % 5), cycle_);
        break;
      case SessionOp::kTelemetry: {
        std::vector<double> row(kTraceColumns.size(), static_cast<double>(arg));
        core_.telemetryRow(++cycle_, row, now_);
        break;
      }
      case SessionOp::kMessage:
        if (Client* c = client(arg)) message(*c, body);
        break;
    }
    collectEvents();
    check();
  }

 private:
  static ServerConfig makeConfig(std::uint8_t flags) {
    ServerConfig c = ServerConfig::withEngineColumns();
    if ((flags & 1) != 0) c.secret = kSecret;
    c.maxSessions = ((flags >> 1) & 3) + 1u;
    c.maxRefusing = 2;
    c.maxQueuedRequests = 4;
    return c;
  }

  Client* client(std::uint8_t arg) {
    if (clients_.empty()) return nullptr;
    return &clients_[arg % clients_.size()];
  }

  void message(Client& c, fivebar::ByteView body) {
    const auto kind = static_cast<SessionMessage>(
        body.empty() ? 0 : body[0] % static_cast<int>(SessionMessage::kCount));
    const std::uint8_t extra = body.size() > 1 ? body[1] : 0;
    Message m = Heartbeat{1, 0};
    switch (kind) {
      case SessionMessage::kHello:
      case SessionMessage::kHelloOld: {
        Hello h;
        h.clientName = c.name;
        h.protocolMinor = kind == SessionMessage::kHello ? 1 : 0;
        h.heartbeatPeriodMs = 20 + extra;
        h.watchdogTimeoutMs = 100 + 4 * extra;
        m = h;
        break;
      }
      case SessionMessage::kAuthResponse: {
        AuthResponse r;
        r.clientNonce.fill(extra);
        if ((extra & 1) != 0 && c.challenge) {
          r.mac = clientMac(kSecret, *c.challenge, r.clientNonce, c.name);
        }
        m = r;
        break;
      }
      case SessionMessage::kHeartbeat:
        m = Heartbeat{extra, 0};
        break;
      case SessionMessage::kTake:
        m = Control{ControlAction::kTake};
        break;
      case SessionMessage::kRelease:
        m = Control{ControlAction::kRelease};
        break;
      case SessionMessage::kArm:
        m = Arm{};
        break;
      case SessionMessage::kStart:
        m = Start{};
        break;
      case SessionMessage::kStop:
        m = Stop{};
        break;
      case SessionMessage::kDisarm:
        m = Disarm{};
        break;
      case SessionMessage::kSetParams:
        m = SetParams{"{\"x\":" + std::to_string(extra) + "}"};
        break;
      case SessionMessage::kGetState:
        m = GetState{};
        break;
      case SessionMessage::kGetParams:
        m = GetParams{};
        break;
      case SessionMessage::kSubscribe:
        m = Subscribe{static_cast<std::uint16_t>(1 + extra), static_cast<std::uint16_t>(extra % 5)};
        break;
      case SessionMessage::kUnsubscribe:
        m = Unsubscribe{};
        break;
      case SessionMessage::kBye:
        m = Bye{ByeReason::kNormal, "bye"};
        break;
      case SessionMessage::kError:
        m = ErrorMessage{ErrorCode::kInternal, (extra & 1) != 0, kNoRequest, "client error"};
        break;
      case SessionMessage::kCount:
        break;
    }
    core_.receive(c.id, encodeMessage(m, c.seq++), now_);
  }

  void collectEvents() {
    while (auto e = core_.nextEvent()) {
      if (std::holds_alternative<server_event::Command>(*e) ||
          std::holds_alternative<server_event::Upload>(*e)) {
        pending_.push_back(std::move(*e));
      } else if (const auto* log = std::get_if<server_event::Log>(&*e)) {
        if (!fivebar::isValidUtf8(log->text)) fail("log line", "not valid UTF-8");
      }
    }
  }

  void answer(std::uint8_t how) {
    if (pending_.empty()) return;
    ServerEvent e = std::move(pending_.front());
    pending_.pop_front();
    if (const auto* c = std::get_if<server_event::Command>(&e)) {
      const ControllerState from = core_.controller().state;
      const auto to = commandTransition(from, c->command);
      if (to && how % 4 != 3) {
        core_.stateChanged(State{c->requestSeq, *to, from, StateReason::kCommanded, cycle_},
                           c->session);
      } else {
        core_.commandRefused(c->session, c->requestSeq, "refused \xff by the fuzzer");
      }
      return;
    }
    const auto& u = std::get<server_event::Upload>(e);
    switch (how % 4) {
      case 0:
        core_.uploadAccepted(u.session, u.requestSeq, cycle_, std::string(64, 'e'), u.json);
        break;
      case 1:
        core_.uploadRejected(u.session, u.requestSeq,
                             {{"a\xff", "b", "not json \xfe", ""}, {"", "", "1", "m"}});
        break;
      case 2:
        core_.uploadBadPayload(u.session, u.requestSeq, "SET_PARAMS payload: syntax \xff error");
        break;
      default:
        core_.uploadFailed(u.session, u.requestSeq, std::string(5000, '\xc3'));
        break;
    }
  }

  void check() {
    std::size_t holders = 0;
    for (Client& c : clients_) {
      ServerSession* s = core_.session(c.id);
      if (!s) continue;
      if (!legalPhaseChange(c.phase, s->phase())) {
        fail("illegal phase change", std::string(sessionPhaseName(c.phase)) + " -> " +
                                         std::string(sessionPhaseName(s->phase())));
      }
      c.phase = s->phase();
      if (s->role() == SessionRole::kController) {
        ++holders;
        if (s->phase() != SessionPhase::kEstablished) fail("control", "held by a closed session");
      }
      drain(c, *s);
      if (s->finished()) {
        core_.remove(c.id);
      }
    }
    if (holders > 1) fail("control", "held by two sessions");
    if (core_.activeSessions() > core_.config().maxSessions) fail("limit", "exceeded");
  }

  void drain(Client& c, ServerSession& s) {
    const fivebar::ByteView out = s.output();
    c.decoder.feed(out);
    s.consumeOutput(out.size());
    while (auto ev = c.decoder.next()) {
      const Frame* f = std::get_if<Frame>(&*ev);
      if (!f) fail("server output", std::get<FrameError>(*ev).message);
      Decoded<Message> d = decodeMessage(*f);
      if (!d) fail("server output does not decode", d.error().message);
      const MessageType type = messageTypeOf(d.value());
      if (messageDirection(type) == Direction::kClientToServer) {
        fail("server output", "a client message: " + std::string(messageTypeName(type)));
      }
      if (const auto* ch = std::get_if<AuthChallenge>(&d.value())) c.challenge = ch->serverNonce;
    }
  }

  ServerCore core_;
  SessionTime now_ = SessionTime{} + std::chrono::seconds(1000);
  std::uint64_t cycle_ = 0;
  std::vector<Client> clients_;
  std::deque<ServerEvent> pending_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  try {
    Harness h(data[0]);
    std::size_t pos = 1;
    while (pos + 4 <= size) {
      const auto op = static_cast<SessionOp>(data[pos] % 8);
      const std::uint8_t arg = data[pos + 1];
      const std::uint16_t length = static_cast<std::uint16_t>(data[pos + 2] | (data[pos + 3] << 8));
      pos += 4;
      std::size_t n = 0;
      if (op != SessionOp::kTime) n = std::min<std::size_t>(length, size - pos);
      h.step(op, arg, fivebar::ByteView(data + pos, n), length);
      pos += n;
    }
  } catch (const std::exception& e) {
    fail("exception escaped", e.what());
  }
  return 0;
}
