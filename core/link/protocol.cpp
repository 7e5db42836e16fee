#include "core/link/protocol.hpp"

namespace fivebar::link {

std::optional<MessageType> toMessageType(std::uint8_t raw) {
  switch (static_cast<MessageType>(raw)) {
    case MessageType::kHello:
    case MessageType::kAuthChallenge:
    case MessageType::kAuthResponse:
    case MessageType::kWelcome:
    case MessageType::kHeartbeat:
    case MessageType::kBye:
    case MessageType::kError:
    case MessageType::kSetParams:
    case MessageType::kParamsAccepted:
    case MessageType::kParamsRejected:
    case MessageType::kGetParams:
    case MessageType::kParams:
    case MessageType::kArm:
    case MessageType::kDisarm:
    case MessageType::kStart:
    case MessageType::kStop:
    case MessageType::kResetFault:
    case MessageType::kGetState:
    case MessageType::kState:
    case MessageType::kControl:
    case MessageType::kControlState:
    case MessageType::kSubscribe:
    case MessageType::kSubscribed:
    case MessageType::kUnsubscribe:
    case MessageType::kTelemetry:
      return static_cast<MessageType>(raw);
  }
  return std::nullopt;
}

std::string_view messageTypeName(MessageType type) {
  switch (type) {
    case MessageType::kHello:
      return "HELLO";
    case MessageType::kAuthChallenge:
      return "AUTH_CHALLENGE";
    case MessageType::kAuthResponse:
      return "AUTH_RESPONSE";
    case MessageType::kWelcome:
      return "WELCOME";
    case MessageType::kHeartbeat:
      return "HEARTBEAT";
    case MessageType::kBye:
      return "BYE";
    case MessageType::kError:
      return "ERROR";
    case MessageType::kSetParams:
      return "SET_PARAMS";
    case MessageType::kParamsAccepted:
      return "PARAMS_ACCEPTED";
    case MessageType::kParamsRejected:
      return "PARAMS_REJECTED";
    case MessageType::kGetParams:
      return "GET_PARAMS";
    case MessageType::kParams:
      return "PARAMS";
    case MessageType::kArm:
      return "ARM";
    case MessageType::kDisarm:
      return "DISARM";
    case MessageType::kStart:
      return "START";
    case MessageType::kStop:
      return "STOP";
    case MessageType::kResetFault:
      return "RESET_FAULT";
    case MessageType::kGetState:
      return "GET_STATE";
    case MessageType::kState:
      return "STATE";
    case MessageType::kControl:
      return "CONTROL";
    case MessageType::kControlState:
      return "CONTROL_STATE";
    case MessageType::kSubscribe:
      return "SUBSCRIBE";
    case MessageType::kSubscribed:
      return "SUBSCRIBED";
    case MessageType::kUnsubscribe:
      return "UNSUBSCRIBE";
    case MessageType::kTelemetry:
      return "TELEMETRY";
  }
  return "UNKNOWN";
}

Direction messageDirection(MessageType type) {
  switch (type) {
    case MessageType::kHeartbeat:
    case MessageType::kBye:
    case MessageType::kError:
      return Direction::kBoth;
    case MessageType::kHello:
    case MessageType::kAuthResponse:
    case MessageType::kSetParams:
    case MessageType::kGetParams:
    case MessageType::kArm:
    case MessageType::kDisarm:
    case MessageType::kStart:
    case MessageType::kStop:
    case MessageType::kResetFault:
    case MessageType::kGetState:
    case MessageType::kControl:
    case MessageType::kSubscribe:
    case MessageType::kUnsubscribe:
      return Direction::kClientToServer;
    case MessageType::kAuthChallenge:
    case MessageType::kWelcome:
    case MessageType::kParamsAccepted:
    case MessageType::kParamsRejected:
    case MessageType::kParams:
    case MessageType::kState:
    case MessageType::kControlState:
    case MessageType::kSubscribed:
    case MessageType::kTelemetry:
      return Direction::kServerToClient;
  }
  return Direction::kBoth;
}

bool allowedDuringHandshake(MessageType type) {
  switch (type) {
    case MessageType::kHello:
    case MessageType::kAuthChallenge:
    case MessageType::kAuthResponse:
    case MessageType::kWelcome:
    case MessageType::kBye:
    case MessageType::kError:
      return true;
    default:
      return false;
  }
}

}  // namespace fivebar::link
