#pragma once
// Controller-state messages: ARM, DISARM, START, STOP, RESET_FAULT, GET_STATE (no payload) and
// STATE. Interface of every struct: see session_messages.hpp.

#include <cstdint>
#include <optional>

#include "core/link/byte_io.hpp"
#include "core/link/controller_state.hpp"
#include "core/link/decoded.hpp"
#include "core/link/empty_message.hpp"
#include "core/link/frame.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link {

/// 0x20..0x25, client -> server, empty payloads.
using Arm = EmptyMessage<MessageType::kArm>;
using Disarm = EmptyMessage<MessageType::kDisarm>;
using Start = EmptyMessage<MessageType::kStart>;
using Stop = EmptyMessage<MessageType::kStop>;
using ResetFault = EmptyMessage<MessageType::kResetFault>;
using GetState = EmptyMessage<MessageType::kGetState>;

/// 0x26, server -> client, binary: u32 request_seq, u8 state, u8 previous, u8 reason,
/// u8 reserved, u64 cycle. Sent on every state change and as the answer to a state command.
struct State {
  static constexpr MessageType kType = MessageType::kState;
  std::uint32_t requestSeq = kNoRequest;
  ControllerState state = ControllerState::kIdle;
  ControllerState previous = ControllerState::kIdle;
  StateReason reason = StateReason::kCommanded;
  /// Controller cycle index at which the state was entered (or reported).
  std::uint64_t cycle = 0;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<State> decodePayload(ByteView payload);
  static Decoded<State> decode(const Frame& frame);
  bool operator==(const State&) const = default;
};

}  // namespace fivebar::link
