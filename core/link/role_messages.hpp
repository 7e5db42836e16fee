#pragma once
// Role messages of protocol 1.1 (docs/link-protocol.md, "Roles"): CONTROL, by which a session
// takes or releases control of the controller, and CONTROL_STATE, the server's answer and its
// announcement of a change of holder. Interface of every struct: see session_messages.hpp.

#include <cstdint>
#include <optional>
#include <string_view>

#include "core/link/byte_io.hpp"
#include "core/link/decoded.hpp"
#include "core/link/frame.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link {

enum class ControlAction : std::uint8_t { kRelease = 0, kTake = 1 };
enum class SessionRole : std::uint8_t { kObserver = 0, kController = 1 };

/// "release", "take".
std::string_view controlActionName(ControlAction action);
/// "observer", "controller".
std::string_view sessionRoleName(SessionRole role);

/// 0x27, client -> server, binary: u8 action (1 take, 0 release), u8[3] reserved.
struct Control {
  static constexpr MessageType kType = MessageType::kControl;
  ControlAction action = ControlAction::kTake;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<Control> decodePayload(ByteView payload);
  static Decoded<Control> decode(const Frame& frame);
  bool operator==(const Control&) const = default;
};

/// 0x28, server -> client, binary: u32 request_seq, u8 role (of the receiving session),
/// u8 held (1 if any session holds control), u16 reserved, u32 holder_session_id (0 if none).
/// The answer to CONTROL, and unsolicited (request_seq kNoRequest) when the holder changes.
struct ControlState {
  static constexpr MessageType kType = MessageType::kControlState;
  std::uint32_t requestSeq = kNoRequest;
  SessionRole role = SessionRole::kObserver;
  bool held = false;
  std::uint32_t holderSessionId = 0;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<ControlState> decodePayload(ByteView payload);
  static Decoded<ControlState> decode(const Frame& frame);
  bool operator==(const ControlState&) const = default;
};

}  // namespace fivebar::link
