#pragma once
// Parameter-set messages: SET_PARAMS, PARAMS_ACCEPTED, PARAMS_REJECTED, GET_PARAMS, PARAMS.
// Interface of every struct: see session_messages.hpp. The parameter set travels as one JSON
// object; its hash is sha256Hex(canonicalJson(set)) (canonical_json.hpp).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/link/byte_io.hpp"
#include "core/link/decoded.hpp"
#include "core/link/empty_message.hpp"
#include "core/link/error_code.hpp"
#include "core/link/frame.hpp"
#include "core/link/protocol.hpp"

namespace fivebar::link {

inline constexpr std::size_t kHashHexDigits = 64;
inline constexpr std::size_t kMaxViolations = 256;
inline constexpr std::size_t kMaxViolationTextBytes = 1024;

/// 0x10, client -> server: the whole parameter set, a UTF-8 JSON object, as the payload.
struct SetParams {
  static constexpr MessageType kType = MessageType::kSetParams;
  std::string json;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<SetParams> decodePayload(ByteView payload);
  static Decoded<SetParams> decode(const Frame& frame);
  bool operator==(const SetParams&) const = default;
};

/// 0x11, server -> client, binary: u32 request_seq, u64 applied_cycle, 64 ASCII hex digits.
struct ParamsAccepted {
  static constexpr MessageType kType = MessageType::kParamsAccepted;
  std::uint32_t requestSeq = kNoRequest;
  /// Controller cycle index from which the new set is in force.
  std::uint64_t appliedCycle = 0;
  /// Hash of the set now active.
  std::string hash;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<ParamsAccepted> decodePayload(ByteView payload);
  static Decoded<ParamsAccepted> decode(const Frame& frame);
  bool operator==(const ParamsAccepted&) const = default;
};

/// One reason why a parameter set was rejected.
struct ParamViolation {
  /// JSON path of the field ("control.pid.kp"); empty for the set as a whole.
  std::string field;
  /// The bound or rule broken, human readable ("[0, 500]", "> 0", "required", "one of pi|pid").
  std::string bound;
  /// The offending value as compact JSON text ("812.5", "\"abc\"", "null" when missing).
  std::string value;
  /// What was expected and what came.
  std::string message;

  bool operator==(const ParamViolation&) const = default;
};

/// 0x12, server -> client, JSON: {"request_seq": n, "violations": [{field, bound, value,
/// message}, ...]} with 1..256 violations.
struct ParamsRejected {
  static constexpr MessageType kType = MessageType::kParamsRejected;
  std::uint32_t requestSeq = kNoRequest;
  std::vector<ParamViolation> violations;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<ParamsRejected> decodePayload(ByteView payload);
  static Decoded<ParamsRejected> decode(const Frame& frame);
  bool operator==(const ParamsRejected&) const = default;
};

/// 0x13, client -> server, empty payload.
using GetParams = EmptyMessage<MessageType::kGetParams>;

/// 0x14, server -> client: u32 request_seq, 64 ASCII hex digits (hash), then the canonical JSON
/// text of the active set to the end of the payload.
struct Params {
  static constexpr MessageType kType = MessageType::kParams;
  std::uint32_t requestSeq = kNoRequest;
  std::string hash;
  std::string json;

  std::optional<LinkError> check() const;
  Bytes encodePayload() const;
  Bytes encode(std::uint32_t sequence) const;
  static Decoded<Params> decodePayload(ByteView payload);
  static Decoded<Params> decode(const Frame& frame);
  bool operator==(const Params&) const = default;
};

}  // namespace fivebar::link
