#include "app/controller/server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>

#include "core/common/error.hpp"
#include "core/common/utf8.hpp"

namespace fivebar::controller {

using namespace fivebar::link;

namespace {

/// Bytes read from one connection per iteration: a flooding client cannot starve the others.
constexpr std::size_t kReadPerIteration = 256 * 1024;

ServerCore makeCore(const ServerConfig& cfg, const ControlLoop& loop) {
  link::ServerConfig c = link::ServerConfig::withEngineColumns();
  c.robot = {cfg.robotId, "five-bar parallel, RR-RR", loop.robotKind()};
  c.sampleTime = loop.Ts();
  c.secret = cfg.secret;
  c.maxSessions = cfg.maxSessions;
  c.uploadDeadline = cfg.uploadBudget + std::chrono::milliseconds(3000);
  return ServerCore(std::move(c));
}

void logLine(const std::string& text) {
  std::fprintf(stderr, "fivebar-controller: %s\n", toValidUtf8(text, 4096).c_str());
}

LoopCommandKind commandKind(MessageType type) {
  switch (type) {
    case MessageType::kArm:
      return LoopCommandKind::kArm;
    case MessageType::kDisarm:
      return LoopCommandKind::kDisarm;
    case MessageType::kStart:
      return LoopCommandKind::kStart;
    case MessageType::kStop:
      return LoopCommandKind::kStop;
    default:
      return LoopCommandKind::kResetFault;
  }
}

}  // namespace

Server::Server(ControlLoop& loop, ServerConfig config,
               std::vector<std::unique_ptr<ActiveSet>>& sets)
    : loop_(loop),
      cfg_(std::move(config)),
      sets_(sets),
      core_(makeCore(cfg_, loop)),
      workers_(UploadRules{cfg_.envelope, loop.Ts(), cfg_.plantType, cfg_.uploadBudget, cfg_.own}) {
  const ActiveSet* s = loop_.active() ? loop_.active() : sets_.back().get();
  core_.setActiveParams(s->hash, s->json);
}

Server::~Server() {
  for (auto& [id, c] : connections_) ::close(c.fd);
  if (listenFd_ >= 0) ::close(listenFd_);
}

bool Server::stopWorkers() {
  return workers_.stop(std::chrono::milliseconds(200));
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
  if (::listen(listenFd_, 64) != 0) throw Error(std::string("listen: ") + std::strerror(errno));
  socklen_t len = sizeof a;
  ::getsockname(listenFd_, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

void Server::run(const std::atomic<bool>& quit) {
  std::vector<pollfd> fds;
  std::vector<SessionId> ids;
  while (!quit.load()) {
    fds.clear();
    ids.clear();
    fds.push_back({listenFd_, POLLIN, 0});
    for (auto& [id, c] : connections_) {
      const ServerSession* s = core_.session(id);
      short ev = 0;
      if (s && s->wantsInput()) ev |= POLLIN;
      if (s && !s->output().empty()) ev |= POLLOUT;
      fds.push_back({c.fd, ev, 0});
      ids.push_back(id);
    }
    ::poll(fds.data(), fds.size(), 2);
    const SessionTime now = SessionClock::now();
    try {
      core_.setController(loop_.state(), loop_.cycle());
      pumpLoop();
      if (fds[0].revents & POLLIN) accept(now);
      for (std::size_t i = 1; i < fds.size(); ++i) {
        auto it = connections_.find(ids[i - 1]);
        if (it == connections_.end()) continue;
        const ServerSession* s = core_.session(it->first);
        if ((fds[i].revents & (POLLHUP | POLLERR)) && (!s || !s->wantsInput())) {
          // Gone while its input was held back (or while closing): nothing more to read.
          core_.transportClosed(it->first, now);
        } else if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) {
          readFrom(it->first, it->second, now);
        }
      }
      iterate(now);
    } catch (const std::exception& e) {
      // Nothing of one iteration may end the process; sessions are guarded one by one inside.
      logLine(std::string("network thread: ") + e.what());
    }
  }
}

void Server::iterate(SessionTime now) {
  handleEvents(now);
  collectVerdicts(now);
  checkApplying();
  pumpLoop();
  distributeTelemetry(now);
  core_.tick(now);
  handleEvents(now);
  for (auto it = connections_.begin(); it != connections_.end();) {
    const SessionId id = it->first;
    writeTo(id, it->second, now);
    const ServerSession* s = core_.session(id);
    if (!s || s->finished()) {
      ::close(it->second.fd);
      core_.remove(id);
      it = connections_.erase(it);
    } else {
      ++it;
    }
  }
  handleEvents(now);
  reportJitter();
}

void Server::accept(SessionTime now) {
  // A bounded number per iteration: the rest wait in the listen backlog.
  for (int n = 0; n < 16; ++n) {
    const int fd = ::accept4(listenFd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    const auto id = core_.accept(now);
    if (!id) {
      ::close(fd);  // even the connections waiting for BUSY are at their bound
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    connections_[*id] = Connection{fd};
  }
}

void Server::readFrom(SessionId id, Connection& c, SessionTime now) {
  std::uint8_t buf[65536];
  std::size_t total = 0;
  while (total < kReadPerIteration) {
    const ServerSession* s = core_.session(id);
    if (!s || !s->wantsInput()) return;
    const ssize_t n = ::recv(c.fd, buf, sizeof buf, 0);
    if (n > 0) {
      total += static_cast<std::size_t>(n);
      core_.receive(id, ByteView(buf, static_cast<std::size_t>(n)), now);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
    core_.transportClosed(id, now);
    return;
  }
}

void Server::writeTo(SessionId id, Connection& c, SessionTime now) {
  ServerSession* s = core_.session(id);
  while (s && !s->output().empty() && s->phase() != SessionPhase::kClosed) {
    const ByteView out = s->output();
    const ssize_t n = ::send(c.fd, out.data(), out.size(), MSG_NOSIGNAL);
    if (n > 0) {
      s->consumeOutput(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
    core_.transportClosed(id, now);
    return;
  }
}

void Server::pumpLoop() {
  LoopEvent e;
  while (loop_.nextEvent(e)) {
    const SessionId session = e.client > 0 ? static_cast<SessionId>(e.client) : 0;
    if (e.kind == LoopEvent::Kind::kRefused) {
      core_.commandRefused(session, e.requestSeq, std::string_view(e.text.data()));
      continue;
    }
    core_.setController(e.state, loop_.cycle());
    core_.stateChanged(State{e.requestSeq, e.state, e.previous, e.reason, e.cycle}, session);
  }
  core_.setController(loop_.state(), loop_.cycle());
}

void Server::handleEvents(SessionTime now) {
  while (auto ev = core_.nextEvent()) {
    if (auto* c = std::get_if<server_event::Command>(&*ev)) {
      if (!loop_.command({commandKind(c->command), static_cast<int>(c->session), c->requestSeq,
                          StateReason::kCommanded})) {
        core_.commandRefused(c->session, c->requestSeq,
                             std::string(messageTypeName(c->command)) +
                                 " refused: the control loop's command queue is full");
      }
    } else if (auto* u = std::get_if<server_event::Upload>(&*ev)) {
      const std::uint64_t job = workers_.submit(std::move(u->json), now);
      validating_[job] = Validating{u->session, u->requestSeq, now + cfg_.uploadBudget};
    } else if (auto* lost = std::get_if<server_event::ControlLost>(&*ev)) {
      loop_.command(
          {LoopCommandKind::kLinkLost, static_cast<int>(lost->session), kNoRequest, lost->reason});
    } else if (auto* sub = std::get_if<server_event::Subscribed>(&*ev)) {
      if (cfg_.reportJitterSeconds > 0 && !jitterStarted_ && sub->decimation > 0) {
        jitterStarted_ = true;
        loop_.startJitterWindow(static_cast<std::size_t>(cfg_.reportJitterSeconds / loop_.Ts()));
      }
    } else if (auto* log = std::get_if<server_event::Log>(&*ev)) {
      logLine(log->text);
    }
  }
}

void Server::collectVerdicts(SessionTime now) {
  while (auto r = workers_.poll()) {
    auto it = validating_.find(r->job);
    if (it == validating_.end()) continue;  // refused at its deadline already: dropped
    const Validating v = it->second;
    validating_.erase(it);
    if (applying_) {
      waitingToApply_.emplace_back(v, std::move(r->verdict));
    } else {
      applyVerdict(v.session, v.requestSeq, std::move(r->verdict), now);
    }
  }
  // Validations over budget are refused now, naming the budget; their verdicts are dropped.
  for (auto it = validating_.begin(); it != validating_.end();) {
    if (now >= it->second.deadline) {
      logLine("session " + std::to_string(it->second.session) + ": upload validation over its " +
              std::to_string(cfg_.uploadBudget.count()) + " ms budget, refused");
      core_.uploadRejected(it->second.session, it->second.requestSeq,
                           {overBudget(cfg_.uploadBudget)});
      it = validating_.erase(it);
    } else {
      ++it;
    }
  }
}

void Server::applyVerdict(SessionId session, std::uint32_t seq, UploadVerdict verdict,
                          SessionTime now) {
  if (!verdict.badPayload.empty()) {
    core_.uploadBadPayload(session, seq, verdict.badPayload);
    return;
  }
  if (!verdict.failure.empty()) {
    core_.uploadFailed(session, seq, verdict.failure);
    return;
  }
  if (!verdict.violations.empty()) {
    core_.uploadRejected(session, seq, std::move(verdict.violations));
    return;
  }
  if (!verdict.set) {
    core_.uploadFailed(session, seq, "the validation gave no verdict");
    return;
  }
  if (loop_.state() == ControllerState::kRunning) {
    core_.uploadRejected(
        session, seq,
        {{"", "only when not running", "null",
          "expected the controller idle, armed, safe_hold or fault, got running (STOP first)"}});
    return;
  }
  ActiveSet* raw = verdict.set.get();
  sets_.push_back(std::move(verdict.set));
  loop_.submit(raw);
  applying_ = Applying{session, seq, raw, now + std::chrono::milliseconds(1000)};
}

void Server::checkApplying() {
  if (!applying_) return;
  const std::int64_t cycle = applying_->set->appliedCycle.load(std::memory_order_acquire);
  if (cycle >= 0) {
    // The loop now uses this set only: the older ones can go, once no run is being prepared
    // from them (a governed START's preparation reads its set off the loop).
    const ActiveSet* keep = applying_->set;
    std::erase_if(sets_, [keep](const std::unique_ptr<ActiveSet>& s) {
      return s.get() != keep && s->preparing.load(std::memory_order_acquire) == 0;
    });
    core_.uploadAccepted(applying_->session, applying_->requestSeq,
                         static_cast<std::uint64_t>(cycle), applying_->set->hash,
                         applying_->set->json);
    applying_.reset();
  } else if (SessionClock::now() > applying_->deadline) {
    core_.uploadFailed(applying_->session, applying_->requestSeq,
                       "the control loop did not take the set within 1 s");
    // The set stays in sets_: the loop may still take it.
    applying_.reset();
  }
  if (!applying_ && !waitingToApply_.empty()) {
    auto [v, verdict] = std::move(waitingToApply_.front());
    waitingToApply_.erase(waitingToApply_.begin());
    applyVerdict(v.session, v.requestSeq, std::move(verdict), SessionClock::now());
  }
}

void Server::distributeTelemetry(SessionTime now) {
  rows_.clear();
  TelemetryRow r;
  while (loop_.nextRow(r)) rows_.push_back(r);
  for (const TelemetryRow& row : rows_) core_.telemetryRow(row.cycle, row.values, now);
}

void Server::reportJitter() {
  if (cfg_.reportJitterSeconds <= 0 || !jitterStarted_ || jitterPrinted_ || !loop_.jitterReady())
    return;
  jitterPrinted_ = true;
  const JitterStats s = loop_.jitterStats();
  std::printf(
      "jitter: %zu periods at %.0f Hz: median %.2f us, p99 %.2f us, p99.9 %.2f us, "
      "min %.2f us, max %.2f us, overruns %llu, telemetry rows dropped %llu, "
      "longest cycle %.2f us of cpu\n",
      s.samples, 1.0 / loop_.Ts(), s.median / 1e3, s.p99 / 1e3, s.p999 / 1e3, s.min / 1e3,
      s.max / 1e3, static_cast<unsigned long long>(s.overruns),
      static_cast<unsigned long long>(loop_.rowsDropped()), s.longestCycleCpu / 1e3);
  std::fflush(stdout);
}

}  // namespace fivebar::controller
