#pragma once
// Any message of protocol version 1 (minor 1 included), and the dispatch from a checked frame to
// the typed decoder of its type.

#include <cstdint>
#include <variant>

#include "core/link/control_messages.hpp"
#include "core/link/decoded.hpp"
#include "core/link/frame.hpp"
#include "core/link/params_messages.hpp"
#include "core/link/role_messages.hpp"
#include "core/link/session_messages.hpp"
#include "core/link/telemetry_messages.hpp"

namespace fivebar::link {

using Message = std::variant<Hello, AuthChallenge, AuthResponse, Welcome, Heartbeat, Bye,
                             ErrorMessage, SetParams, ParamsAccepted, ParamsRejected, GetParams,
                             Params, Arm, Disarm, Start, Stop, ResetFault, GetState, State, Control,
                             ControlState, Subscribe, Subscribed, Unsubscribe, Telemetry>;

/// The typed message of a frame from FrameDecoder. Never throws. Errors: UNKNOWN_TYPE for a
/// type number version 1 does not define, BAD_PAYLOAD for a payload that does not fit its type.
Decoded<Message> decodeMessage(const Frame& frame);
/// The frame of any message. Throws std::invalid_argument if the message's check() fails.
Bytes encodeMessage(const Message& message, std::uint32_t sequence);
MessageType messageTypeOf(const Message& message);

}  // namespace fivebar::link
