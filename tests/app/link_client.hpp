#pragma once
// A blocking POSIX client of the controller link (docs/link-protocol.md) for tests: connect to
// 127.0.0.1, handshake (with or without a shared secret), send messages or raw bytes, wait for
// messages of one type with a timeout. It sends a HEARTBEAT every period while it waits, unless
// told to stay silent.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>

#include "core/link/challenge_response.hpp"
#include "core/link/frame_decoder.hpp"
#include "core/link/message.hpp"

namespace fivebar::testing {

class LinkClient {
 public:
  LinkClient() = default;
  LinkClient(const LinkClient&) = delete;
  LinkClient& operator=(const LinkClient&) = delete;
  ~LinkClient() { close(); }

  /// Connects to 127.0.0.1:port. Throws std::runtime_error.
  void connect(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("socket failed");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
      throw std::runtime_error("connect to 127.0.0.1:" + std::to_string(port) + " failed");
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }

  /// HELLO (and AUTH_RESPONSE when challenged). Returns WELCOME, or the ERROR that refused us.
  /// `minor` is HELLO's protocol_minor (1: roles; 0: a 1.0 client, which sends none).
  std::variant<link::Welcome, link::ErrorMessage> handshake(const std::string& name,
                                                            const std::string& secret = {},
                                                            std::uint32_t periodMs = 100,
                                                            std::uint32_t timeoutMs = 500,
                                                            std::uint16_t minor = 1) {
    link::Hello h;
    h.clientName = name;
    h.heartbeatPeriodMs = periodMs;
    h.watchdogTimeoutMs = timeoutMs;
    h.protocolMinor = minor;
    send(h);
    auto first = nextMessage(3000);
    if (!first) throw std::runtime_error("no answer to HELLO");
    if (auto* ch = std::get_if<link::AuthChallenge>(&*first)) {
      link::AuthResponse r;
      r.clientNonce = link::randomNonce();
      r.mac = link::clientMac(link::asBytes(secret), ch->serverNonce, r.clientNonce, name);
      send(r);
      auto second = nextMessage(3000);
      if (!second) throw std::runtime_error("no answer to AUTH_RESPONSE");
      if (auto* w = std::get_if<link::Welcome>(&*second)) {
        if (!w->serverProof ||
            !link::macEqual(
                *w->serverProof,
                link::serverProof(link::asBytes(secret), ch->serverNonce, r.clientNonce, name)))
          throw std::runtime_error("the server's proof is wrong");
        return established(*w);
      }
      if (auto* e = std::get_if<link::ErrorMessage>(&*second)) return *e;
      throw std::runtime_error("unexpected answer to AUTH_RESPONSE");
    }
    if (auto* w = std::get_if<link::Welcome>(&*first)) return established(*w);
    if (auto* e = std::get_if<link::ErrorMessage>(&*first)) return *e;
    throw std::runtime_error("unexpected answer to HELLO");
  }

  /// CONTROL take (or release): the CONTROL_STATE that answers it, or the ERROR that refused it
  /// (protocol 1.1; docs/link-protocol.md, "Roles").
  std::variant<link::ControlState, link::ErrorMessage> control(
      link::ControlAction action = link::ControlAction::kTake, int timeoutMs = 2000) {
    const std::uint32_t seq = send(link::Control{action});
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    while (std::chrono::steady_clock::now() < until) {
      auto m = nextMessage(50);
      if (!m) {
        if (closed_) break;
        continue;
      }
      if (auto* cs = std::get_if<link::ControlState>(&*m); cs && cs->requestSeq == seq) return *cs;
      if (auto* e = std::get_if<link::ErrorMessage>(&*m); e && e->requestSeq == seq) return *e;
    }
    throw std::runtime_error("no answer to CONTROL");
  }
  /// Takes control; throws if refused.
  void takeControl() {
    auto r = control(link::ControlAction::kTake);
    if (auto* e = std::get_if<link::ErrorMessage>(&r))
      throw std::runtime_error("CONTROL refused: " + e->text);
  }

  /// Sends a message; returns its sequence number.
  std::uint32_t send(const link::Message& m) {
    const std::uint32_t seq = seq_++;
    sendRaw(link::encodeMessage(m, seq));
    return seq;
  }
  /// Raw bytes (malformed frames); false when the connection is gone.
  bool sendRaw(const link::Bytes& bytes) {
    std::size_t off = 0;
    while (off < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return false;
      off += static_cast<std::size_t>(n);
    }
    return true;
  }
  std::uint32_t nextSequence() { return seq_++; }

  /// The next decoded message within timeoutMs (nullopt on timeout or when closed). Decoder
  /// errors are thrown.
  std::optional<link::Message> nextMessage(int timeoutMs) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    while (true) {
      while (auto ev = decoder_.next()) {
        if (auto* f = std::get_if<link::Frame>(&*ev)) {
          auto d = link::decodeMessage(*f);
          if (!d)
            throw std::runtime_error("undecodable frame from the server: " + d.error().message);
          return d.value();
        }
        throw std::runtime_error("framing error from the server: " +
                                 std::get<link::FrameError>(*ev).message);
      }
      if (closed_) return std::nullopt;
      heartbeatIfDue();
      const auto now = std::chrono::steady_clock::now();
      if (now >= until) return std::nullopt;
      const int wait = static_cast<int>(std::min<long>(
          20, std::chrono::duration_cast<std::chrono::milliseconds>(until - now).count() + 1));
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, wait) > 0) {
        std::uint8_t buf[65536];
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n <= 0) {
          closed_ = true;
        } else {
          decoder_.feed(link::ByteView(buf, static_cast<std::size_t>(n)));
        }
      }
    }
  }

  /// The next message of type M within timeoutMs, skipping others (kept for later in the
  /// skipped queue only for ERROR and STATE).
  template <typename M>
  std::optional<M> waitFor(int timeoutMs) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            until - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) return std::nullopt;
      auto m = nextMessage(static_cast<int>(left));
      if (!m) {
        if (closed_) return std::nullopt;
        continue;
      }
      if (auto* x = std::get_if<M>(&*m)) return *x;
      if (auto* e = std::get_if<link::ErrorMessage>(&*m)) lastError_ = *e;
    }
  }

  /// True once the server closed the connection (reads returned 0).
  bool waitClosed(int timeoutMs) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    while (!closed_ && std::chrono::steady_clock::now() < until) {
      try {
        auto m = nextMessage(50);
        if (m) {
          if (auto* e = std::get_if<link::ErrorMessage>(&*m)) lastError_ = *e;
        }
      } catch (const std::runtime_error&) {
      }
    }
    return closed_;
  }

  void setSilent(bool silent) { silent_ = silent; }
  bool closed() const { return closed_; }
  const std::optional<link::ErrorMessage>& lastError() const { return lastError_; }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  link::Welcome established(const link::Welcome& w) {
    periodMs_ = w.heartbeatPeriodMs;
    lastBeat_ = std::chrono::steady_clock::now();
    established_ = true;
    return w;
  }
  void heartbeatIfDue() {
    if (!established_ || silent_ || closed_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - lastBeat_ >= std::chrono::milliseconds(periodMs_)) {
      link::Heartbeat hb;
      hb.sentNs = static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count());
      send(hb);
      lastBeat_ = now;
    }
  }

  int fd_ = -1;
  std::uint32_t seq_ = 0;
  link::FrameDecoder decoder_;
  bool closed_ = false, established_ = false, silent_ = false;
  std::uint32_t periodMs_ = 100;
  std::chrono::steady_clock::time_point lastBeat_{};
  std::optional<link::ErrorMessage> lastError_;
};

}  // namespace fivebar::testing
