#pragma once
// The canonical JSON text of a parameter set, and its hash as carried by PARAMS_ACCEPTED and
// PARAMS: sha256Hex(canonical text). The rules (docs/link-protocol.md, "Canonical JSON"):
// strict parse (json_text.hpp), then compact printing with object keys sorted by their UTF-8
// bytes, no whitespace, strings escaped only where JSON requires, numbers as parsed (integers
// stay integers, other numbers in shortest round-trip form).

#include <string>
#include <string_view>

#include "core/link/decoded.hpp"

namespace fivebar::link {

/// Canonical text of any strict JSON value. Error: BAD_PAYLOAD, with what was wrong.
Decoded<std::string> canonicalJson(std::string_view text);
/// sha256Hex(canonicalJson(text)): 64 lowercase hex digits.
Decoded<std::string> parameterSetHash(std::string_view text);

}  // namespace fivebar::link
