#pragma once
// The network side of fivebar-controller: a thin socket adapter around link::ServerCore (the
// protocol, sans-I/O, core/link/server_session.hpp). One network thread owns the sockets and
// poll(); uploads are validated on UploadWorkers' threads; the real-time loop is reached only
// through ControlLoop's hand-overs. The network thread never waits for a validation or the
// loop: heartbeats and the other sessions are served meanwhile. An exception on the network
// side ends that session only (ERROR(INTERNAL)), never the process.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/controller/control_loop.hpp"
#include "app/controller/envelope.hpp"
#include "app/controller/upload_worker.hpp"
#include "core/link/protocol.hpp"
#include "core/link/server_session.hpp"

namespace fivebar::controller {

inline constexpr std::uint32_t kDefaultMaxSessions = 8;
inline constexpr std::uint32_t kMaxMaxSessions = 64;

struct ServerConfig {
  std::string listenAddress = "127.0.0.1";
  std::uint16_t port = link::kDefaultPort;
  std::optional<link::Bytes> secret;  ///< set: every client must authenticate
  Envelope envelope = Envelope::builtin();
  std::string plantType = "model";
  std::string robotId = "fivebar-sim-01";
  double reportJitterSeconds = 0;  ///< > 0: print loop period statistics after this long
  std::uint32_t maxSessions = kDefaultMaxSessions;  ///< --max-sessions, 1..64
  std::chrono::milliseconds uploadBudget = kDefaultUploadBudget;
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
  /// Stops the upload workers; false if one is still inside a validation (see UploadWorkers).
  bool stopWorkers();

 private:
  struct Connection {
    int fd = -1;
  };
  struct Applying {
    link::SessionId session = 0;
    std::uint32_t requestSeq = 0;
    ActiveSet* set = nullptr;
    link::SessionTime deadline{};
  };
  struct Validating {
    link::SessionId session = 0;
    std::uint32_t requestSeq = 0;
    link::SessionTime deadline{};
  };

  void iterate(link::SessionTime now);
  void accept(link::SessionTime now);
  void readFrom(link::SessionId id, Connection& c, link::SessionTime now);
  void writeTo(link::SessionId id, Connection& c, link::SessionTime now);
  void pumpLoop();
  void handleEvents(link::SessionTime now);
  void collectVerdicts(link::SessionTime now);
  void applyVerdict(link::SessionId session, std::uint32_t seq, UploadVerdict verdict,
                    link::SessionTime now);
  void checkApplying();
  void distributeTelemetry(link::SessionTime now);
  void reportJitter();

  ControlLoop& loop_;
  ServerConfig cfg_;
  std::vector<std::unique_ptr<ActiveSet>>& sets_;
  link::ServerCore core_;
  UploadWorkers workers_;
  int listenFd_ = -1;
  std::map<link::SessionId, Connection> connections_;
  std::map<std::uint64_t, Validating> validating_;
  /// Verdicts that wait until the set before them is in force.
  std::vector<std::pair<Validating, UploadVerdict>> waitingToApply_;
  std::optional<Applying> applying_;
  std::vector<TelemetryRow> rows_;
  bool jitterStarted_ = false, jitterPrinted_ = false;
};

}  // namespace fivebar::controller
