// fivebar-controller: the core controller at Ts against a simulated plant (or a RobotIo of a
// real robot), serving the link protocol (docs/link-protocol.md, docs/controller.md).

#include <arpa/inet.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/controller/control_loop.hpp"
#include "app/controller/server.hpp"
#include "core/common/error.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/param_files.hpp"
#include "core/link/challenge_response.hpp"
#include "core/params/param_json.hpp"

namespace {

std::atomic<bool> gQuit{false};
void onSignal(int) {
  gQuit.store(true);
}

bool isLoopback(const std::string& addr) {
  in_addr a{};
  if (inet_pton(AF_INET, addr.c_str(), &a) != 1) return false;
  return (ntohl(a.s_addr) >> 24) == 127;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace fivebar;
  using namespace fivebar::controller;
  checkStdoutAtExit("fivebar-controller");  // stdout that cannot be written: exit 1, the reason
  CLI::App app{"fivebar-controller: the real-time FIVEBAR controller behind the link protocol"};
  app.get_formatter()->column_width(32);  // "--plant TEXT:{model,bullet}" and its text apart
  app.set_version_flag("--version", "fivebar-controller " FIVEBAR_VERSION,
                       "Print the version and exit");
  std::string plant = "model", paramsFile, envelopeFile, listen = "127.0.0.1", secretFile;
  std::string robotId = "fivebar-sim-01";
  int port = link::kDefaultPort, priority = 80;
  int maxSessions = static_cast<int>(kDefaultMaxSessions);
  double rate = 4000.0, reportJitter = 0;
  app.add_option("--plant", plant, "simulated plant: model or bullet")
      ->check(CLI::IsMember({"model", "bullet"}));
  app.add_option("--params", paramsFile, "parameter set active at start (default: built-in)");
  app.add_option("--envelope", envelopeFile, "parameter envelope JSON (default: built-in)");
  app.add_option("--listen", listen,
                 "IPv4 address to listen on; not loopback requires --secret-file");
  app.add_option("--port", port, "TCP port (0: pick a free one)")->check(CLI::Range(0, 65535));
  app.add_option("--secret-file", secretFile,
                 "shared secret (>= 16 bytes): clients must authenticate");
  app.add_option("--rate", rate, "control rate (Hz)")->check(CLI::Range(100.0, 20000.0));
  app.add_option("--priority", priority, "SCHED_FIFO priority of the loop")
      ->check(CLI::Range(1, 99));
  app.add_option("--robot-id", robotId, "robot id announced in WELCOME");
  app.add_option("--max-sessions", maxSessions,
                 "connection limit: the connection above it is refused with ERROR(BUSY)")
      ->check(CLI::Range(1, static_cast<int>(kMaxMaxSessions)));
  app.add_option("--report-jitter", reportJitter,
                 "print loop period statistics over SECONDS, counted from the first SUBSCRIBE")
      ->check(CLI::Range(0.001, 60.0));
  CLI11_PARSE(app, argc, argv);

  try {
    ServerConfig cfg;
    cfg.listenAddress = listen;
    cfg.port = static_cast<std::uint16_t>(port);
    cfg.plantType = plant;
    cfg.robotId = robotId;
    cfg.reportJitterSeconds = reportJitter;
    cfg.maxSessions = static_cast<std::uint32_t>(maxSessions);
    if (!envelopeFile.empty()) cfg.envelope = Envelope::fromFile(envelopeFile);
    if (!secretFile.empty()) {
      const std::string s = readTextFile(secretFile);
      if (s.size() < link::kMinSecretSize)
        throw Error("--secret-file: expected at least 16 bytes, got " + std::to_string(s.size()));
      cfg.secret = link::Bytes(s.begin(), s.end());
    }
    if (!isLoopback(listen) && !cfg.secret)
      throw Error("--listen " + listen +
                  ": expected --secret-file for an address other than loopback");

    const double Ts = 1.0 / rate;
    ParamSet p = paramsFile.empty() ? ParamSet{} : readParamsFile(paramsFile);
    resolveScenarioFile(p);  // the operator's own file, read once at start
    p.plant.type = parseEnum<PlantType>(plant, "--plant");
    p.controller.Ts = Ts;
    validate(p);
    // The start set is the controller's own (the fixed rules hold trivially); its ranges must
    // hold too.
    if (auto v = checkEnvelope(p, p, cfg.envelope); !v.empty())
      throw Error("the start parameter set is outside the envelope: " + v.front().message);
    cfg.own = p;
    std::vector<std::unique_ptr<ActiveSet>> sets;
    sets.push_back(makeActiveSet(p));

    ControlLoop loop(std::make_unique<SimulatedRobotIo>(p, plant, Ts), Ts, sets.back().get());
    Server server(loop, cfg, sets);
    const std::uint16_t bound = server.listen();
    signal(SIGINT, onSignal);
    signal(SIGTERM, onSignal);
    signal(SIGPIPE, SIG_IGN);
    std::fprintf(stderr, "fivebar-controller: %s\n", loop.start(priority).c_str());
    std::printf("listening on %s:%u\n", listen.c_str(), static_cast<unsigned>(bound));
    flushStdout();  // whoever waits for this line must get it: a failure ends the controller
    server.run(gQuit);
    const bool prepared = loop.stop(std::chrono::milliseconds(500));
    if (!server.stopWorkers() || !prepared) {
      // A validation or a governed run's preparation is still running: leave without waiting.
      std::fflush(stdout);
      std::fflush(stderr);
      ::_exit(0);
    }
    return 0;
  } catch (const FileError& e) {
    std::fprintf(stderr, "fivebar-controller: failed: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fivebar-controller: %s\n", e.what());
    return 2;
  }
}
