#pragma once
// Error codes of the link: the `code` of an ERROR message on the wire, and the code of every
// error the decoders report locally (the same numbers; TRUNCATED is local only).

#include <cstdint>
#include <string>
#include <string_view>

namespace fivebar::link {

enum class ErrorCode : std::uint16_t {
  kBadMagic = 1,            ///< A frame did not start with 'FBLK'.
  kUnsupportedVersion = 2,  ///< Header version or HELLO protocol_version is not 1.
  kFrameTooLarge = 3,       ///< payload_length above the maximum frame size.
  kBadChecksum = 4,         ///< CRC-32 mismatch.
  kUnknownType = 5,         ///< A valid frame of a type version 1 does not define.
  kBadPayload = 6,          ///< A payload that does not fit its type's layout.
  kUnexpectedMessage = 7,   ///< Valid message, wrong direction or wrong session phase.
  kAuthFailed = 8,          ///< Wrong MAC or proof, or authentication required but refused.
  kHandshakeTimeout = 9,    ///< No WELCOME within 5 s of connecting.
  kWatchdogTimeout = 10,    ///< No frame from the peer within the watchdog timeout.
  kCommandRefused = 11,     ///< ARM/START/... not allowed in the controller's state.
  kTooManyErrors = 12,      ///< Framing error budget exceeded; the connection closes.
  kBusy = 13,               ///< Another client holds the controller.
  kInternal = 14,           ///< The sender failed internally.
  kTruncated = 15,          ///< Local only: the stream ended inside a frame.
};

/// "BAD_MAGIC", ... as in the specification; "UNKNOWN_ERROR_CODE" for other numbers.
std::string_view errorCodeName(ErrorCode code);

/// An error found while decoding or checking a message: what was expected and what came.
struct LinkError {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;

  bool operator==(const LinkError&) const = default;
};

}  // namespace fivebar::link
