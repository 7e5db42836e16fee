#include "core/link/error_code.hpp"

namespace fivebar::link {

std::string_view errorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::kBadMagic:
      return "BAD_MAGIC";
    case ErrorCode::kUnsupportedVersion:
      return "UNSUPPORTED_VERSION";
    case ErrorCode::kFrameTooLarge:
      return "FRAME_TOO_LARGE";
    case ErrorCode::kBadChecksum:
      return "BAD_CHECKSUM";
    case ErrorCode::kUnknownType:
      return "UNKNOWN_TYPE";
    case ErrorCode::kBadPayload:
      return "BAD_PAYLOAD";
    case ErrorCode::kUnexpectedMessage:
      return "UNEXPECTED_MESSAGE";
    case ErrorCode::kAuthFailed:
      return "AUTH_FAILED";
    case ErrorCode::kHandshakeTimeout:
      return "HANDSHAKE_TIMEOUT";
    case ErrorCode::kWatchdogTimeout:
      return "WATCHDOG_TIMEOUT";
    case ErrorCode::kCommandRefused:
      return "COMMAND_REFUSED";
    case ErrorCode::kTooManyErrors:
      return "TOO_MANY_ERRORS";
    case ErrorCode::kBusy:
      return "BUSY";
    case ErrorCode::kInternal:
      return "INTERNAL";
    case ErrorCode::kTruncated:
      return "TRUNCATED";
  }
  return "UNKNOWN_ERROR_CODE";
}

}  // namespace fivebar::link
