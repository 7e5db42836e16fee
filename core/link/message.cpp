#include "core/link/message.hpp"

#include "core/common/hex.hpp"

namespace fivebar::link {

namespace {

template <typename M>
Decoded<Message> as(const Frame& frame) {
  Decoded<M> decoded = M::decodePayload(frame.payload);
  if (!decoded) {
    return decoded.error();
  }
  return Message(std::move(decoded).value());
}

}  // namespace

Decoded<Message> decodeMessage(const Frame& frame) {
  const auto type = frame.messageType();
  if (!type) {
    return LinkError{ErrorCode::kUnknownType,
                     "expected a message type of protocol version 1 (0x01..0x07, 0x10..0x14, "
                     "0x20..0x28, 0x30..0x33), got type 0x" +
                         toHex(ByteView(&frame.type, 1)) + " (frame sequence " +
                         std::to_string(frame.sequence) + ", " +
                         std::to_string(frame.payload.size()) + " payload bytes)"};
  }
  switch (*type) {
    case MessageType::kHello:
      return as<Hello>(frame);
    case MessageType::kAuthChallenge:
      return as<AuthChallenge>(frame);
    case MessageType::kAuthResponse:
      return as<AuthResponse>(frame);
    case MessageType::kWelcome:
      return as<Welcome>(frame);
    case MessageType::kHeartbeat:
      return as<Heartbeat>(frame);
    case MessageType::kBye:
      return as<Bye>(frame);
    case MessageType::kError:
      return as<ErrorMessage>(frame);
    case MessageType::kSetParams:
      return as<SetParams>(frame);
    case MessageType::kParamsAccepted:
      return as<ParamsAccepted>(frame);
    case MessageType::kParamsRejected:
      return as<ParamsRejected>(frame);
    case MessageType::kGetParams:
      return as<GetParams>(frame);
    case MessageType::kParams:
      return as<Params>(frame);
    case MessageType::kArm:
      return as<Arm>(frame);
    case MessageType::kDisarm:
      return as<Disarm>(frame);
    case MessageType::kStart:
      return as<Start>(frame);
    case MessageType::kStop:
      return as<Stop>(frame);
    case MessageType::kResetFault:
      return as<ResetFault>(frame);
    case MessageType::kGetState:
      return as<GetState>(frame);
    case MessageType::kState:
      return as<State>(frame);
    case MessageType::kControl:
      return as<Control>(frame);
    case MessageType::kControlState:
      return as<ControlState>(frame);
    case MessageType::kSubscribe:
      return as<Subscribe>(frame);
    case MessageType::kSubscribed:
      return as<Subscribed>(frame);
    case MessageType::kUnsubscribe:
      return as<Unsubscribe>(frame);
    case MessageType::kTelemetry:
      return as<Telemetry>(frame);
  }
  return LinkError{ErrorCode::kUnknownType, "expected a known message type, got an unhandled one"};
}

Bytes encodeMessage(const Message& message, std::uint32_t sequence) {
  return std::visit([sequence](const auto& m) { return m.encode(sequence); }, message);
}

MessageType messageTypeOf(const Message& message) {
  return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kType; }, message);
}

}  // namespace fivebar::link
