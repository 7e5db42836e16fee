#pragma once
// The network side of fivebar-controller: one thread, non-blocking POSIX sockets and poll(),
// several clients, the protocol of core/link (docs/link-protocol.md). It never touches the
// real-time loop's data except through ControlLoop's hand-overs.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/controller/control_loop.hpp"
#include "app/controller/envelope.hpp"
#include "core/link/byte_io.hpp"
#include "core/link/message.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::controller {

struct ServerConfig {
  std::string listenAddress = "127.0.0.1";
  std::uint16_t port = link::kDefaultPort;
  std::optional<link::Bytes> secret;  ///< set: every client must authenticate
  Envelope envelope = Envelope::builtin();
  ParamSet own;  ///< the controller's own set (its start set): the envelope's fixed rules
  std::string plantType = "model";
  std::string robotId = "fivebar-sim-01";
  double reportJitterSeconds = 0;  ///< > 0: print loop period statistics after this long
};

class Server {
 public:
  Server(ControlLoop& loop, ServerConfig config, std::vector<std::unique_ptr<ActiveSet>>& sets);
  ~Server();
  /// Binds and listens; returns the port (the one picked when config.port is 0). Throws
  /// fivebar::Error.
  std::uint16_t listen();
  /// Serves until quit becomes true.
  void run(const std::atomic<bool>& quit);

  struct Client;

 private:
  void accept();
  void readFrom(Client& c);
  void handleFrame(Client& c, const link::Frame& f);
  void handleMessage(Client& c, std::uint32_t seq, const link::Message& m);
  void protocolError(Client& c, link::ErrorCode code, const std::string& text, std::uint32_t seq);
  void sendError(Client& c, link::ErrorCode code, bool fatal, std::uint32_t seq,
                 const std::string& text);
  void send(Client& c, const link::Message& m);
  void flush(Client& c);
  void closeClient(Client& c, std::optional<link::StateReason> linkLost);
  void welcome(Client& c, const std::optional<link::Mac>& proof);
  void setParams(Client& c, std::uint32_t seq, const std::string& json);
  void loopCommand(Client& c, std::uint32_t seq, LoopCommandKind kind);
  bool pumpEvents(int client = -2, std::uint32_t seq = 0);
  void distributeTelemetry(std::int64_t now);
  void flushTelemetry(Client& c);
  void timers(std::int64_t now);

  ControlLoop& loop_;
  ServerConfig cfg_;
  std::vector<std::unique_ptr<ActiveSet>>& sets_;
  int listenFd_ = -1;
  int nextId_ = 0;
  int owner_ = -1;  ///< the client that last commanded ARM/START: its loss means safe_hold
  std::map<int, std::unique_ptr<Client>> clients_;
  std::vector<TelemetryRow> rows_;
  bool jitterStarted_ = false, jitterPrinted_ = false;
};

/// Builds an ActiveSet from an already validated set (network thread).
std::unique_ptr<ActiveSet> makeActiveSet(const ParamSet& p);

}  // namespace fivebar::controller
