#include "core/link/controller_state.hpp"

#include <array>

namespace fivebar::link {

namespace {

constexpr std::array<std::string_view, 5> kStateNames{"idle", "armed", "running", "safe_hold",
                                                      "fault"};
constexpr std::array<std::string_view, 8> kReasonNames{
    "commanded",       "startup",        "report",       "watchdog_timeout",
    "connection_lost", "fault_detected", "run_complete", "client_bye"};

}  // namespace

std::optional<ControllerState> toControllerState(std::uint8_t raw) {
  if (raw < kStateNames.size()) {
    return static_cast<ControllerState>(raw);
  }
  return std::nullopt;
}

std::string_view controllerStateName(ControllerState state) {
  const auto i = static_cast<std::size_t>(state);
  return i < kStateNames.size() ? kStateNames[i] : std::string_view("unknown");
}

std::optional<ControllerState> controllerStateFromName(std::string_view name) {
  for (std::size_t i = 0; i < kStateNames.size(); ++i) {
    if (kStateNames[i] == name) {
      return static_cast<ControllerState>(i);
    }
  }
  return std::nullopt;
}

std::optional<StateReason> toStateReason(std::uint8_t raw) {
  if (raw < kReasonNames.size()) {
    return static_cast<StateReason>(raw);
  }
  return std::nullopt;
}

std::string_view stateReasonName(StateReason reason) {
  const auto i = static_cast<std::size_t>(reason);
  return i < kReasonNames.size() ? kReasonNames[i] : std::string_view("unknown");
}

std::optional<ControllerState> commandTransition(ControllerState from, MessageType command) {
  using S = ControllerState;
  switch (command) {
    case MessageType::kArm:
      if (from == S::kIdle) return S::kArmed;
      return std::nullopt;
    case MessageType::kStart:
      if (from == S::kArmed) return S::kRunning;
      return std::nullopt;
    case MessageType::kStop:
      if (from == S::kRunning) return S::kArmed;
      return std::nullopt;
    case MessageType::kDisarm:
      if (from == S::kFault) return S::kFault;
      return S::kIdle;
    case MessageType::kResetFault:
      if (from == S::kFault) return S::kIdle;
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

}  // namespace fivebar::link
