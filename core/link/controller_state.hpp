#pragma once
// The controller's states, the reasons it changes state, and the command transitions of the
// state machine (docs/link-protocol.md, "Controller states").

#include <cstdint>
#include <optional>
#include <string_view>

#include "core/link/protocol.hpp"

namespace fivebar::link {

enum class ControllerState : std::uint8_t {
  kIdle = 0,      ///< Drives disabled (zero torque); parameters may be uploaded.
  kArmed = 1,     ///< Controller closed around the current position, waiting for START.
  kRunning = 2,   ///< Following the reference trajectory.
  kSafeHold = 3,  ///< Link lost or watchdog fired: holds position, ignores motion commands.
  kFault = 4,     ///< A limit was exceeded: drives disabled until RESET_FAULT.
};

enum class StateReason : std::uint8_t {
  kCommanded = 0,        ///< A client command (request_seq names it).
  kStartup = 1,          ///< The controller started.
  kReport = 2,           ///< No change: answer to GET_STATE or a no-op DISARM.
  kWatchdogTimeout = 3,  ///< No frame from the client within the watchdog timeout.
  kConnectionLost = 4,   ///< The client's connection closed without BYE.
  kFaultDetected = 5,    ///< A joint, torque or tracking limit was exceeded.
  kRunComplete = 6,      ///< The reference trajectory ended.
  kClientBye = 7,        ///< The client said BYE while armed or running.
};

std::optional<ControllerState> toControllerState(std::uint8_t raw);
/// "idle", "armed", "running", "safe_hold", "fault".
std::string_view controllerStateName(ControllerState state);
std::optional<ControllerState> controllerStateFromName(std::string_view name);

std::optional<StateReason> toStateReason(std::uint8_t raw);
/// "commanded", "startup", ... as in the specification.
std::string_view stateReasonName(StateReason reason);

/// The state that ARM, DISARM, START, STOP or RESET_FAULT leads to from `from`; nullopt if the
/// controller refuses it there (COMMAND_REFUSED) or `command` is no state command.
/// DISARM is never refused: from idle and fault it leaves the state as it is.
std::optional<ControllerState> commandTransition(ControllerState from, MessageType command);

}  // namespace fivebar::link
