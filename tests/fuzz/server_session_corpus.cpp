// Writes the seed corpus of server_session_fuzz into the directory given as argument: sessions
// that handshake (with and without the secret), take control, command, upload, subscribe, send
// garbage, go silent or over the connection limit.

#include <cstdio>
#include <fstream>
#include <string>

#include "core/link/message.hpp"
#include "tests/fuzz/server_session_input.hpp"

namespace {

using namespace fivebar::link;
using namespace fivebar::link::fuzz;
using M = SessionMessage;

bool write(const std::string& path, const fivebar::Bytes& body) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(body.data()), static_cast<std::streamsize>(body.size()));
  return static_cast<bool>(out);
}

fivebar::Bytes controllerSession(std::uint8_t flags, bool secret) {
  fivebar::Bytes b{flags};
  appendStep(b, SessionOp::kAccept, 0);
  appendMessage(b, 0, M::kHello, 80);
  if (secret) appendMessage(b, 0, M::kAuthResponse, 3);
  appendMessage(b, 0, M::kTake);
  appendMessage(b, 0, M::kSetParams, 4);
  appendMessage(b, 0, M::kGetState);
  appendTime(b, 50);
  appendStep(b, SessionOp::kAnswer, 0);
  appendMessage(b, 0, M::kArm);
  appendStep(b, SessionOp::kAnswer, 0);
  appendMessage(b, 0, M::kStart);
  appendStep(b, SessionOp::kAnswer, 0);
  appendMessage(b, 0, M::kSubscribe, 0);
  for (int i = 0; i < 6; ++i) appendStep(b, SessionOp::kTelemetry, static_cast<std::uint8_t>(i));
  appendTime(b, 30);
  appendMessage(b, 0, M::kHeartbeat);
  appendMessage(b, 0, M::kRelease);
  appendMessage(b, 0, M::kStop);
  appendStep(b, SessionOp::kAnswer, 3);
  appendMessage(b, 0, M::kBye);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: server_session_corpus DIRECTORY\n");
    return 2;
  }
  const std::string dir = argv[1];
  int files = 0;
  auto put = [&](const std::string& name, const fivebar::Bytes& body) {
    if (!write(dir + "/" + name, body)) return false;
    ++files;
    return true;
  };
  if (!put("controller", controllerSession(0x06, false))) return 1;
  if (!put("controller-secret", controllerSession(0x07, true))) return 1;

  // Two sessions: roles, an observer's commands, a refused take, the holder going silent.
  fivebar::Bytes two{0x02};
  appendStep(two, SessionOp::kAccept, 0);
  appendStep(two, SessionOp::kAccept, 0);
  appendMessage(two, 0, M::kHello);
  appendMessage(two, 1, M::kHello);
  appendMessage(two, 0, M::kTake);
  appendMessage(two, 1, M::kTake);
  appendMessage(two, 1, M::kStart);
  appendMessage(two, 1, M::kStop);
  appendStep(two, SessionOp::kAnswer, 0);
  appendStep(two, SessionOp::kState, 2);
  appendMessage(two, 0, M::kRelease);
  for (int i = 0; i < 8; ++i) {
    appendMessage(two, 1, M::kHeartbeat);
    appendTime(two, 100);
  }
  if (!put("two-sessions", two)) return 1;

  // Over the limit, garbage, a wrong MAC, a raw invalid UTF-8 HELLO.
  fivebar::Bytes bad{0x01};
  appendStep(bad, SessionOp::kAccept, 0);
  appendStep(bad, SessionOp::kAccept, 0);
  appendStep(bad, SessionOp::kAccept, 0);
  appendStep(bad, SessionOp::kBytes, 0, encodeFrame(MessageType::kHello, 0, fivebar::Bytes{0xFF}));
  appendMessage(bad, 1, M::kHello);
  appendMessage(bad, 1, M::kAuthResponse, 2);
  appendMessage(bad, 2, M::kHelloOld);
  appendTime(bad, 1000);
  appendStep(bad, SessionOp::kBytes, 2, fivebar::Bytes{'G', 'E', 'T', ' ', '/'});
  appendTime(bad, 5000);
  appendStep(bad, SessionOp::kClose, 0);
  if (!put("attacks", bad)) return 1;

  std::printf("server_session_corpus: wrote %d files to %s\n", files, dir.c_str());
  return 0;
}
