#pragma once
// One valid message of every type of protocol version 1, for the link tests.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/link/message.hpp"

namespace fivebar::link::test {

inline std::string sampleHash() {
  return std::string(64, 'a').replace(0, 6, "0123ef");
}

inline Welcome sampleWelcome() {
  Welcome w;
  w.serverName = "fivebar-controller 0.1.0";
  w.robot = {"fivebar-sim-01", "five-bar parallel, RR-RR", "simulated"};
  w.units = {{"length", "m"}, {"time", "s"}, {"angle", "rad"}, {"torque", "N*m"}};
  w.capabilities = {"params", "telemetry", "arm", "control"};
  w.sampleTime = 0.00025;
  for (std::string_view c : kTraceColumns) {
    w.traceColumns.emplace_back(c);
    w.traceUnits.emplace_back(c == "k" ? "1" : "");
  }
  w.state = ControllerState::kIdle;
  w.paramsHash = sampleHash();
  Mac proof{};
  for (std::size_t i = 0; i < proof.size(); ++i) proof[i] = static_cast<std::uint8_t>(i * 7);
  w.serverProof = proof;
  w.protocolMinor = 1;
  w.sessionId = 3;
  w.maxSessions = 8;
  return w;
}

inline Telemetry sampleTelemetry(std::uint64_t firstRow = 40, std::uint16_t rows = 3) {
  Telemetry t;
  t.firstRowSeq = firstRow;
  t.columnCount = static_cast<std::uint16_t>(kTraceColumns.size());
  t.rowCount = rows;
  for (std::size_t i = 0; i < std::size_t{rows} * t.columnCount; ++i) {
    t.values.push_back(0.25 * static_cast<double>(i) - 3.0);
  }
  t.values[1] = std::numeric_limits<double>::quiet_NaN();
  t.values[2] = -std::numeric_limits<double>::infinity();
  t.values[3] = -0.0;
  return t;
}

inline std::vector<Message> sampleMessages() {
  AuthChallenge challenge;
  for (std::size_t i = 0; i < challenge.serverNonce.size(); ++i) {
    challenge.serverNonce[i] = static_cast<std::uint8_t>(0xA0 + i);
  }
  AuthResponse response;
  for (std::size_t i = 0; i < response.clientNonce.size(); ++i) {
    response.clientNonce[i] = static_cast<std::uint8_t>(i);
    response.mac[i] = static_cast<std::uint8_t>(255 - i);
  }
  ParamsRejected rejected;
  rejected.requestSeq = 12;
  rejected.violations = {
      {"control.pid.kp", "[0, 500]", "812.5", "expected kp in [0, 500], got 812.5"},
      {"control.mode", "one of pi|pid", "\"pd\"", "expected pi or pid, got pd"},
      {"", "required", "null", "expected field 'plant', got nothing"}};
  return {
      Hello{1, "fivebar-studio 0.1.0 \xc3\xa9", 50, 400, 1},
      challenge,
      response,
      sampleWelcome(),
      Heartbeat{123456789012345ULL, 123456000000000ULL},
      Bye{ByeReason::kShuttingDown, "controller shutting down"},
      ErrorMessage{ErrorCode::kCommandRefused, false, 7, "ARM refused: expected idle, got running"},
      SetParams{R"({"control":{"mode":"pid","pid":{"kp":120.5,"ki":3,"kd":0.25}},"name":"x"})"},
      ParamsAccepted{11, 987654321ULL, sampleHash()},
      rejected,
      GetParams{},
      Params{13, sampleHash(), R"({"control":{"mode":"pid"},"name":"x"})"},
      Arm{},
      Disarm{},
      Start{},
      Stop{},
      ResetFault{},
      GetState{},
      State{14, ControllerState::kRunning, ControllerState::kArmed, StateReason::kCommanded, 4000},
      Control{ControlAction::kTake},
      ControlState{16, SessionRole::kController, true, 3},
      Subscribe{4, 64},
      Subscribed{15, 4, 64, 21},
      Unsubscribe{},
      sampleTelemetry(),
  };
}

}  // namespace fivebar::link::test
