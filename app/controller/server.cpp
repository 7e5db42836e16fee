#include "app/controller/server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/common/sha256.hpp"
#include "core/link/canonical_json.hpp"
#include "core/link/challenge_response.hpp"
#include "core/link/frame_decoder.hpp"
#include "core/link/heartbeat_negotiation.hpp"
#include "core/link/message.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::controller {

using namespace fivebar::link;

namespace {

std::int64_t nowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}
constexpr std::int64_t kMs = 1000000;
constexpr std::size_t kMaxOutBytes = 16u << 20;  // a client slower than this loses telemetry

const std::vector<std::string>& traceUnits() {
  static const std::vector<std::string> u{"s",     "m", "m",   "m/s", "m/s",   "m/s^2", "m/s^2",
                                          "m",     "m", "m/s", "m/s", "m/s^2", "m/s^2", "m/s^2",
                                          "m/s^2", "m", "rad", "rad", "N*m",   "N*m",   "1"};
  return u;
}

std::string clip(std::string s, std::size_t n) {
  if (s.size() > n) s.resize(n);
  while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xC0) == 0x80) s.pop_back();
  if (!s.empty() && static_cast<unsigned char>(s.back()) >= 0xC0) s.pop_back();
  return s;
}

}  // namespace

struct Server::Client {
  enum class Phase { kHandshake, kAuth, kEstablished } phase = Phase::kHandshake;
  int id = 0;
  int fd = -1;
  FrameDecoder decoder;
  Bytes out;
  std::size_t outPos = 0;
  std::uint32_t outSeq = 0;
  bool closing = false;  ///< close once `out` is flushed
  bool dead = false;
  std::string name;
  Nonce serverNonce{};
  HeartbeatTiming timing{kDefaultHeartbeatPeriodMs, kDefaultWatchdogTimeoutMs};
  std::int64_t acceptedAt = 0, lastRx = 0, lastHeartbeat = 0;
  std::uint64_t peerSentNs = 0;
  std::deque<std::int64_t> errorTimes;
  // Telemetry subscription.
  std::uint16_t decimation = 0, rowsPerFrame = 0;
  std::uint64_t firstCycle = 0, pendingFirst = 0;
  std::uint16_t pendingRows = 0;
  std::int64_t pendingSince = 0;
  std::vector<double> pending;
};

std::unique_ptr<ActiveSet> makeActiveSet(const ParamSet& p) {
  auto s = std::make_unique<ActiveSet>();
  s->params = p;
  const Decoded<std::string> canon = canonicalJson(toJson(p).dump());
  if (!canon) throw Error("canonical JSON of the parameter set: " + canon.error().message);
  s->json = canon.value();
  s->hash = sha256Hex(s->json);
  s->controller = std::make_unique<Controller>(p);
  s->trajectory = Trajectory::fromScenario(p.scenario);
  return s;
}

Server::Server(ControlLoop& loop, ServerConfig config,
               std::vector<std::unique_ptr<ActiveSet>>& sets)
    : loop_(loop), cfg_(std::move(config)), sets_(sets) {}

Server::~Server() {
  for (auto& [id, c] : clients_) ::close(c->fd);
  if (listenFd_ >= 0) ::close(listenFd_);
}

std::uint16_t Server::listen() {
  listenFd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listenFd_ < 0) throw Error(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(listenFd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(cfg_.port);
  if (::inet_pton(AF_INET, cfg_.listenAddress.c_str(), &a.sin_addr) != 1)
    throw Error("--listen: expected an IPv4 address, got " + cfg_.listenAddress);
  if (::bind(listenFd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
    throw Error("bind " + cfg_.listenAddress + ":" + std::to_string(cfg_.port) + ": " +
                std::strerror(errno));
  if (::listen(listenFd_, 16) != 0) throw Error(std::string("listen: ") + std::strerror(errno));
  socklen_t len = sizeof a;
  ::getsockname(listenFd_, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

void Server::run(const std::atomic<bool>& quit) {
  std::vector<pollfd> fds;
  std::vector<int> ids;
  while (!quit.load()) {
    fds.clear();
    ids.clear();
    fds.push_back({listenFd_, POLLIN, 0});
    for (auto& [id, c] : clients_) {
      short ev = POLLIN;
      if (c->outPos < c->out.size()) ev |= POLLOUT;
      fds.push_back({c->fd, ev, 0});
      ids.push_back(id);
    }
    ::poll(fds.data(), fds.size(), 2);
    if (fds[0].revents & POLLIN) accept();
    for (std::size_t i = 1; i < fds.size(); ++i) {
      auto it = clients_.find(ids[i - 1]);
      if (it == clients_.end()) continue;
      Client& c = *it->second;
      if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) readFrom(c);
      if (!c.dead && (fds[i].revents & POLLOUT)) flush(c);
    }
    pumpEvents();
    const std::int64_t now = nowNs();
    distributeTelemetry(now);
    timers(now);
    for (auto it = clients_.begin(); it != clients_.end();) {
      Client& c = *it->second;
      if (!c.dead) flush(c);
      if (c.closing && c.outPos >= c.out.size()) c.dead = true;
      if (c.dead) {
        ::close(c.fd);
        it = clients_.erase(it);
      } else {
        ++it;
      }
    }
    if (cfg_.reportJitterSeconds > 0 && jitterStarted_ && !jitterPrinted_ && loop_.jitterReady()) {
      jitterPrinted_ = true;
      const JitterStats s = loop_.jitterStats();
      std::printf(
          "jitter: %zu periods at %.0f Hz: median %.2f us, p99 %.2f us, p99.9 %.2f us, "
          "min %.2f us, max %.2f us, overruns %llu, telemetry rows dropped %llu\n",
          s.samples, 1.0 / loop_.Ts(), s.median / 1e3, s.p99 / 1e3, s.p999 / 1e3, s.min / 1e3,
          s.max / 1e3, static_cast<unsigned long long>(s.overruns),
          static_cast<unsigned long long>(loop_.rowsDropped()));
      std::fflush(stdout);
    }
  }
}

void Server::accept() {
  while (true) {
    const int fd = ::accept4(listenFd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    auto c = std::make_unique<Client>();
    c->id = nextId_++;
    c->fd = fd;
    c->acceptedAt = c->lastRx = nowNs();
    clients_[c->id] = std::move(c);
  }
}

void Server::readFrom(Client& c) {
  std::uint8_t buf[65536];
  while (!c.dead && !c.closing) {
    const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
    if (n > 0) {
      c.decoder.feed(ByteView(buf, static_cast<std::size_t>(n)));
      while (!c.dead && !c.closing) {
        auto ev = c.decoder.next();
        if (!ev) break;
        if (auto* f = std::get_if<Frame>(&*ev)) {
          c.lastRx = nowNs();
          handleFrame(c, *f);
        } else {
          const FrameError& e = std::get<FrameError>(*ev);
          if (e.fatal)
            sendError(c, e.code, true, kNoRequest, e.message);
          else
            protocolError(c, e.code, e.message, kNoRequest);
        }
      }
      continue;
    }
    if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
      if (auto e = c.decoder.finish())
        std::fprintf(stderr, "client %d: %s\n", c.id, e->message.c_str());
      closeClient(c, StateReason::kConnectionLost);
    }
    return;
  }
}

void Server::closeClient(Client& c, std::optional<StateReason> linkLost) {
  if (linkLost && owner_ == c.id && c.phase == Client::Phase::kEstablished) {
    loop_.command({LoopCommandKind::kLinkLost, c.id, kNoRequest, *linkLost});
    owner_ = -1;
  }
  c.dead = true;
}

void Server::sendError(Client& c, ErrorCode code, bool fatal, std::uint32_t seq,
                       const std::string& text) {
  ErrorMessage e;
  e.code = code;
  e.fatal = fatal;
  e.requestSeq = seq;
  e.text = clip(text, kMaxErrorTextBytes);
  send(c, e);
  if (fatal) {
    c.closing = true;
    if (owner_ == c.id && c.phase == Client::Phase::kEstablished) {
      loop_.command({LoopCommandKind::kLinkLost, c.id, kNoRequest,
                     code == ErrorCode::kWatchdogTimeout ? StateReason::kWatchdogTimeout
                                                         : StateReason::kConnectionLost});
      owner_ = -1;
    }
  }
}

void Server::protocolError(Client& c, ErrorCode code, const std::string& text, std::uint32_t seq) {
  if (c.phase != Client::Phase::kEstablished) {
    sendError(c, code, true, seq, text);
    return;
  }
  const std::int64_t now = nowNs();
  c.errorTimes.push_back(now);
  while (!c.errorTimes.empty() && now - c.errorTimes.front() > 10000 * kMs)
    c.errorTimes.pop_front();
  if (c.errorTimes.size() >= 5) {
    sendError(c, ErrorCode::kTooManyErrors, true, kNoRequest,
              "5 errors within 10 s; last: " + text);
    return;
  }
  sendError(c, code, false, seq, text);
}

void Server::send(Client& c, const Message& m) {
  const Bytes frame = encodeMessage(m, c.outSeq++);
  if (c.outPos > 0 && c.outPos == c.out.size()) {
    c.out.clear();
    c.outPos = 0;
  }
  c.out.insert(c.out.end(), frame.begin(), frame.end());
}

void Server::flush(Client& c) {
  while (c.outPos < c.out.size()) {
    const ssize_t n = ::send(c.fd, c.out.data() + c.outPos, c.out.size() - c.outPos, MSG_NOSIGNAL);
    if (n > 0) {
      c.outPos += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) break;
    closeClient(c, StateReason::kConnectionLost);
    return;
  }
  if (c.outPos == c.out.size()) {
    c.out.clear();
    c.outPos = 0;
  } else if (c.outPos > (1u << 20)) {
    c.out.erase(c.out.begin(), c.out.begin() + static_cast<long>(c.outPos));
    c.outPos = 0;
  }
}

void Server::handleFrame(Client& c, const Frame& f) {
  const Decoded<Message> d = decodeMessage(f);
  if (!d) {
    if (f.type == static_cast<std::uint8_t>(MessageType::kError)) {
      std::fprintf(stderr, "client %d sent a malformed ERROR: %s\n", c.id,
                   d.error().message.c_str());
      return;
    }
    protocolError(c, d.error().code, d.error().message, f.sequence);
    return;
  }
  const MessageType type = messageTypeOf(d.value());
  if (messageDirection(type) == Direction::kServerToClient) {
    protocolError(c, ErrorCode::kUnexpectedMessage,
                  "expected a client message, got " + std::string(messageTypeName(type)),
                  f.sequence);
    return;
  }
  const bool established = c.phase == Client::Phase::kEstablished;
  if (!established && !allowedDuringHandshake(type)) {
    sendError(c, ErrorCode::kUnexpectedMessage, true, f.sequence,
              "expected HELLO or AUTH_RESPONSE during the handshake, got " +
                  std::string(messageTypeName(type)));
    return;
  }
  if (established && (type == MessageType::kHello || type == MessageType::kAuthResponse)) {
    protocolError(c, ErrorCode::kUnexpectedMessage,
                  "expected no " + std::string(messageTypeName(type)) + " after WELCOME",
                  f.sequence);
    return;
  }
  handleMessage(c, f.sequence, d.value());
}

void Server::welcome(Client& c, const std::optional<Mac>& proof) {
  const ActiveSet* s = loop_.active();
  Welcome w;
  w.serverName = "fivebar-controller 0.1.0";
  w.robot = {cfg_.robotId, "five-bar parallel, RR-RR", loop_.robotKind()};
  w.units = {{"length", "m"}, {"angle", "rad"}, {"time", "s"}, {"torque", "N*m"}};
  w.capabilities = {"params", "telemetry", "arm"};
  w.sampleTime = loop_.Ts();
  for (auto col : kTraceColumns) w.traceColumns.emplace_back(col);
  w.traceUnits = traceUnits();
  w.heartbeatPeriodMs = c.timing.periodMs;
  w.watchdogTimeoutMs = c.timing.timeoutMs;
  w.maxFrameSize = static_cast<std::uint32_t>(kMaxFrameSize);
  w.state = loop_.state();
  w.paramsHash = s->hash;
  w.serverProof = proof;
  send(c, w);
  c.phase = Client::Phase::kEstablished;
  c.lastHeartbeat = 0;
}

void Server::handleMessage(Client& c, std::uint32_t seq, const Message& m) {
  if (const auto* h = std::get_if<Hello>(&m)) {
    if (c.phase != Client::Phase::kHandshake) {
      sendError(c, ErrorCode::kUnexpectedMessage, true, seq, "expected AUTH_RESPONSE, got HELLO");
      return;
    }
    if (h->protocolVersion != kProtocolVersion) {
      sendError(c, ErrorCode::kUnsupportedVersion, true, seq,
                "expected protocol version 1, got " + std::to_string(h->protocolVersion));
      return;
    }
    c.name = h->clientName;
    c.timing = negotiateHeartbeat(h->heartbeatPeriodMs, h->watchdogTimeoutMs);
    if (cfg_.secret) {
      AuthChallenge ch;
      c.serverNonce = randomNonce();
      ch.serverNonce = c.serverNonce;
      send(c, ch);
      c.phase = Client::Phase::kAuth;
    } else {
      welcome(c, std::nullopt);
    }
    return;
  }
  if (const auto* r = std::get_if<AuthResponse>(&m)) {
    if (c.phase != Client::Phase::kAuth) {
      sendError(c, ErrorCode::kUnexpectedMessage, true, seq, "expected HELLO, got AUTH_RESPONSE");
      return;
    }
    const Mac want = clientMac(*cfg_.secret, c.serverNonce, r->clientNonce, c.name);
    if (!macEqual(want, r->mac)) {
      std::fprintf(stderr, "client %d (%s): authentication failed\n", c.id, c.name.c_str());
      sendError(c, ErrorCode::kAuthFailed, true, seq,
                "expected the MAC of the shared secret, got another");
      return;
    }
    welcome(c, serverProof(*cfg_.secret, c.serverNonce, r->clientNonce, c.name));
    return;
  }
  if (const auto* hb = std::get_if<Heartbeat>(&m)) {
    c.peerSentNs = hb->sentNs;
    return;
  }
  if (std::get_if<Bye>(&m)) {
    closeClient(c, StateReason::kClientBye);
    return;
  }
  if (const auto* e = std::get_if<ErrorMessage>(&m)) {
    std::fprintf(stderr, "client %d: ERROR %s: %s\n", c.id,
                 std::string(errorCodeName(e->code)).c_str(), e->text.c_str());
    if (e->fatal) closeClient(c, StateReason::kConnectionLost);
    return;
  }
  if (const auto* sp = std::get_if<SetParams>(&m)) {
    setParams(c, seq, sp->json);
    return;
  }
  if (std::get_if<GetParams>(&m)) {
    const ActiveSet* s = loop_.active();
    Params p;
    p.requestSeq = seq;
    p.hash = s->hash;
    p.json = s->json;
    send(c, p);
    return;
  }
  if (std::get_if<GetState>(&m)) {
    pumpEvents();
    State st;
    st.requestSeq = seq;
    st.state = st.previous = loop_.state();
    st.reason = StateReason::kReport;
    st.cycle = loop_.cycle();
    send(c, st);
    return;
  }
  if (std::get_if<Arm>(&m)) return loopCommand(c, seq, LoopCommandKind::kArm);
  if (std::get_if<Disarm>(&m)) return loopCommand(c, seq, LoopCommandKind::kDisarm);
  if (std::get_if<Start>(&m)) return loopCommand(c, seq, LoopCommandKind::kStart);
  if (std::get_if<Stop>(&m)) return loopCommand(c, seq, LoopCommandKind::kStop);
  if (std::get_if<ResetFault>(&m)) return loopCommand(c, seq, LoopCommandKind::kResetFault);
  if (const auto* sub = std::get_if<Subscribe>(&m)) {
    c.decimation = sub->decimation;
    const std::uint32_t perFrame20ms =
        static_cast<std::uint32_t>(0.02 / (loop_.Ts() * sub->decimation));
    c.rowsPerFrame = sub->maxRowsPerFrame != 0
                         ? sub->maxRowsPerFrame
                         : static_cast<std::uint16_t>(
                               std::clamp<std::uint32_t>(perFrame20ms, 1, kMaxTelemetryRows));
    c.firstCycle = loop_.cycle() + 1;
    c.pending.clear();
    c.pendingRows = 0;
    c.pendingFirst = 0;
    Subscribed s;
    s.requestSeq = seq;
    s.decimation = c.decimation;
    s.rowsPerFrame = c.rowsPerFrame;
    s.columnCount = static_cast<std::uint16_t>(kRowColumns);
    send(c, s);
    if (cfg_.reportJitterSeconds > 0 && !jitterStarted_) {
      jitterStarted_ = true;
      loop_.startJitterWindow(static_cast<std::size_t>(cfg_.reportJitterSeconds / loop_.Ts()));
    }
    return;
  }
  if (std::get_if<Unsubscribe>(&m)) {
    c.decimation = 0;
    c.pending.clear();
    c.pendingRows = 0;
    Subscribed s;
    s.requestSeq = seq;
    send(c, s);
    return;
  }
  protocolError(c, ErrorCode::kUnexpectedMessage, "expected a client request", seq);
}

void Server::loopCommand(Client& c, std::uint32_t seq, LoopCommandKind kind) {
  if (kind == LoopCommandKind::kArm || kind == LoopCommandKind::kStart) owner_ = c.id;
  if (!loop_.command({kind, c.id, seq, StateReason::kCommanded})) {
    sendError(c, ErrorCode::kInternal, false, seq, "the control loop's command queue is full");
    return;
  }
  // The loop answers within a cycle; waiting keeps the answers in the order of the requests.
  const std::int64_t until = nowNs() + 1000 * kMs;
  while (!pumpEvents(c.id, seq)) {
    if (nowNs() > until) {
      sendError(c, ErrorCode::kInternal, false, seq, "the control loop did not answer within 1 s");
      return;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
}

bool Server::pumpEvents(int client, std::uint32_t seq) {
  bool seen = false;
  LoopEvent e;
  while (loop_.nextEvent(e)) {
    if (e.client >= 0 && e.client == client && e.requestSeq == seq) seen = true;
    if (e.kind == LoopEvent::Kind::kRefused) {
      auto it = clients_.find(e.client);
      if (it != clients_.end())
        sendError(*it->second, ErrorCode::kCommandRefused, false, e.requestSeq, e.text.data());
      continue;
    }
    State st;
    st.state = e.state;
    st.previous = e.previous;
    st.reason = e.reason;
    st.cycle = e.cycle;
    for (auto& [id, c] : clients_) {
      if (c->phase != Client::Phase::kEstablished || c->dead || c->closing) continue;
      st.requestSeq = id == e.client ? e.requestSeq : kNoRequest;
      send(*c, st);
    }
  }
  return seen;
}

void Server::setParams(Client& c, std::uint32_t seq, const std::string& json) {
  ParamsRejected rej;
  rej.requestSeq = seq;
  ParamSet p;
  // Every violation: the engine's bounds, the workspace, the envelope (envelope.hpp).
  rej.violations = checkUpload(json, cfg_.own, cfg_.envelope, p);
  if (loop_.state() == ControllerState::kRunning && rej.violations.size() < kMaxViolations) {
    rej.violations.push_back(
        {"", "only when not running", "null",
         "expected the controller idle, armed, safe_hold or fault, got running (STOP first)"});
  }
  if (!rej.violations.empty()) {
    if (rej.violations.size() > kMaxViolations) rej.violations.resize(kMaxViolations);
    send(c, rej);
    return;
  }
  std::unique_ptr<ActiveSet> set;
  try {
    set = makeActiveSet(p);
    // The hash is that of the text the client sent, in canonical form (link section 8.5).
    const Decoded<std::string> canon = canonicalJson(json);
    if (!canon) throw Error(canon.error().message);
    set->json = canon.value();
    set->hash = sha256Hex(set->json);
  } catch (const std::exception& e) {
    sendError(c, ErrorCode::kInternal, false, seq,
              std::string("building the controller: ") + e.what());
    return;
  }
  ActiveSet* raw = set.get();
  sets_.push_back(std::move(set));
  loop_.submit(raw);
  const std::int64_t until = nowNs() + 1000 * kMs;
  while (raw->appliedCycle.load(std::memory_order_acquire) < 0) {
    if (nowNs() > until) {
      sendError(c, ErrorCode::kInternal, false, seq,
                "the control loop did not take the set within 1 s");
      return;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
  // The loop now uses `raw` only: the older sets can go.
  sets_.erase(sets_.begin(), sets_.end() - 1);
  ParamsAccepted acc;
  acc.requestSeq = seq;
  acc.appliedCycle = static_cast<std::uint64_t>(raw->appliedCycle.load());
  acc.hash = raw->hash;
  send(c, acc);
  // Other clients learn of the change unsolicited.
  Params unsolicited;
  unsolicited.hash = raw->hash;
  unsolicited.json = raw->json;
  for (auto& [id, other] : clients_) {
    if (id != c.id && other->phase == Client::Phase::kEstablished && !other->closing &&
        !other->dead)
      send(*other, unsolicited);
  }
}

void Server::flushTelemetry(Client& c) {
  if (c.pendingRows == 0) return;
  if (c.out.size() - c.outPos < kMaxOutBytes) {
    Telemetry t;
    t.firstRowSeq = c.pendingFirst;
    t.columnCount = static_cast<std::uint16_t>(kRowColumns);
    t.rowCount = c.pendingRows;
    t.values = std::move(c.pending);
    send(c, t);
  }
  // else: the client does not keep up; these rows are lost (visible as a gap).
  c.pending.clear();
  c.pendingRows = 0;
}

void Server::distributeTelemetry(std::int64_t now) {
  rows_.clear();
  TelemetryRow r;
  while (loop_.nextRow(r)) rows_.push_back(r);
  for (auto& [id, cp] : clients_) {
    Client& c = *cp;
    if (c.decimation == 0 || c.dead || c.closing) continue;
    for (const TelemetryRow& row : rows_) {
      if (row.cycle < c.firstCycle || (row.cycle - c.firstCycle) % c.decimation != 0) continue;
      const std::uint64_t seq = (row.cycle - c.firstCycle) / c.decimation;
      if (c.pendingRows > 0 && seq != c.pendingFirst + c.pendingRows) flushTelemetry(c);
      if (c.pendingRows == 0) {
        c.pendingFirst = seq;
        c.pendingSince = now;
      }
      c.pending.insert(c.pending.end(), row.values.begin(), row.values.end());
      if (++c.pendingRows >= c.rowsPerFrame) flushTelemetry(c);
    }
    if (c.pendingRows > 0 && now - c.pendingSince >= 20 * kMs) flushTelemetry(c);
  }
}

void Server::timers(std::int64_t now) {
  for (auto& [id, cp] : clients_) {
    Client& c = *cp;
    if (c.dead || c.closing) continue;
    if (c.phase != Client::Phase::kEstablished) {
      if (now - c.acceptedAt > static_cast<std::int64_t>(kHandshakeTimeoutMs) * kMs)
        sendError(c, ErrorCode::kHandshakeTimeout, true, kNoRequest,
                  "expected WELCOME within 5 s of connecting");
      continue;
    }
    if (now - c.lastRx > static_cast<std::int64_t>(c.timing.timeoutMs) * kMs) {
      sendError(c, ErrorCode::kWatchdogTimeout, true, kNoRequest,
                "expected a frame within " + std::to_string(c.timing.timeoutMs) + " ms, got none");
      continue;
    }
    if (now - c.lastHeartbeat >= static_cast<std::int64_t>(c.timing.periodMs) * kMs) {
      Heartbeat hb;
      hb.sentNs = static_cast<std::uint64_t>(now);
      hb.echoNs = c.peerSentNs;
      send(c, hb);
      c.lastHeartbeat = now;
    }
  }
}

}  // namespace fivebar::controller
