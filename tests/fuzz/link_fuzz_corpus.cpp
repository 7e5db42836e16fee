// Writes the seed corpus of link_decoder_fuzz into the directory given as argument: one
// payload-mode file per message type and a few stream-mode files of valid frames.

#include <cstdio>
#include <fstream>
#include <string>

#include "core/link/message.hpp"
#include "tests/fuzz/link_fuzz_input.hpp"

namespace {

using namespace fivebar::link;

std::vector<Message> seeds() {
  Welcome w;
  w.serverName = "fivebar-controller";
  w.robot = {"sim-01", "five-bar", "simulated"};
  w.units = {{"length", "m"}, {"angle", "rad"}};
  w.capabilities = {"params", "telemetry"};
  w.sampleTime = 0.00025;
  for (std::string_view c : kTraceColumns) {
    w.traceColumns.emplace_back(c);
    w.traceUnits.emplace_back("");
  }
  w.paramsHash = std::string(64, 'c');
  w.serverProof = Mac{};
  Telemetry t;
  t.columnCount = 3;
  t.rowCount = 2;
  t.values = {0.0, 1.5, -2.0, 0.00025, 1.25, 3.0};
  ParamsRejected rejected{4, {{"control.kp", "[0, 500]", "900", "expected kp <= 500, got 900"}}};
  return {Hello{1, "studio", 100, 500, 1},
          AuthChallenge{},
          AuthResponse{},
          w,
          Heartbeat{1, 2},
          Bye{ByeReason::kNormal, "bye"},
          ErrorMessage{ErrorCode::kBadPayload, false, 3, "expected 4 bytes, got 5"},
          SetParams{R"({"control":{"kp":120,"ki":[1,2.5]},"name":"x"})"},
          ParamsAccepted{3, 400, std::string(64, 'a')},
          rejected,
          GetParams{},
          Params{5, std::string(64, 'b'), R"({"kp":1})"},
          Arm{},
          Disarm{},
          Start{},
          Stop{},
          ResetFault{},
          GetState{},
          State{6, ControllerState::kArmed, ControllerState::kIdle, StateReason::kCommanded, 8},
          Control{ControlAction::kTake},
          ControlState{9, SessionRole::kObserver, true, 2},
          Subscribe{4, 0},
          Subscribed{7, 4, 32, 3},
          Unsubscribe{},
          t};
}

bool write(const std::string& path, std::uint8_t mode, const Bytes& body) {
  std::ofstream out(path, std::ios::binary);
  out.put(static_cast<char>(mode));
  out.write(reinterpret_cast<const char*>(body.data()), static_cast<std::streamsize>(body.size()));
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: link_fuzz_corpus DIRECTORY\n");
    return 2;
  }
  const std::string dir = argv[1];
  int files = 0;
  Bytes stream;
  std::uint32_t seq = 0;
  for (const Message& m : seeds()) {
    const Bytes frame = encodeMessage(m, seq++);
    Bytes payload{static_cast<std::uint8_t>(messageTypeOf(m))};
    payload.insert(payload.end(), frame.begin() + kHeaderSize, frame.end());
    const std::string name(messageTypeName(messageTypeOf(m)));
    if (!write(dir + "/payload-" + name, fuzz::kPayloadMode, payload)) return 1;
    if (!write(dir + "/frame-" + name, 0x0E, frame)) return 1;
    stream.insert(stream.end(), frame.begin(), frame.end());
    files += 2;
  }
  if (!write(dir + "/stream-all", 0x00, stream)) return 1;
  if (!write(dir + "/stream-all-small-limit", fuzz::kSmallLimit | 0x20, stream)) return 1;
  Bytes noisy{'x', 'y', 'z'};
  noisy.insert(noisy.end(), stream.begin(), stream.begin() + 200);
  if (!write(dir + "/stream-noisy", 0x04, noisy)) return 1;
  std::printf("link_fuzz_corpus: wrote %d files to %s\n", files + 3, dir.c_str());
  return 0;
}
