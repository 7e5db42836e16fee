#pragma once
// Strict parsing and canonical printing of the JSON texts carried by the link (handshake
// information, parameter sets, rejections). Strict means: RFC 8259 syntax, well-formed UTF-8,
// no duplicate object keys, no number outside the range of a binary64 double, and nesting at
// most kMaxJsonDepth deep. Nothing here throws.

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/link/decoded.hpp"

namespace fivebar::link {

inline constexpr std::size_t kMaxJsonDepth = 64;

/// Parses one JSON value. `what` names the text in error messages ("SET_PARAMS payload").
/// Errors have code BAD_PAYLOAD.
Decoded<nlohmann::json> parseJsonStrict(std::string_view text, std::string_view what);
/// As parseJsonStrict, and the value must be an object.
Decoded<nlohmann::json> parseJsonObject(std::string_view text, std::string_view what);
/// Compact text: keys in byte order, no whitespace, numbers in shortest round-trip form.
/// Precondition: every string in `value` is valid UTF-8 (true for what the parsers return).
std::string dumpJson(const nlohmann::json& value);

}  // namespace fivebar::link
