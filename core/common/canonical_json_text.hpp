#pragma once
// The canonical JSON printing of docs/link-protocol.md section 8.5, shared by the link
// (fivebar::link::canonicalJson, the hash of an uploaded set) and the parameter set
// (fivebar::canonicalText / paramsHash), so that both give the same bytes: no whitespace, object
// members sorted by the UTF-8 bytes of their keys, strings escaped only where JSON requires,
// integers as integers, and every other number as the shortest digit string that reads back to
// the same double (std::to_chars), laid out as 8.5 says.

#include <string>

#include <nlohmann/json.hpp>

namespace fivebar {

/// A binary64 as canonical JSON prints it (section 8.5): the digits of std::to_chars' shortest
/// round-trip form; with the value 0.D x 10^n, plain decimal with at least one digit after the
/// point when -4 < n <= 15 ("120.0", "0.00025", "-0.0"), else d[.ddd]e+XX / e-XX with at least
/// two exponent digits ("1e-05", "1e+15"). Non-finite values (never in a strict parse) print as
/// "null".
std::string canonicalNumber(double v);

/// The canonical text of a JSON value. Strings with malformed UTF-8 (never in a strict parse)
/// have each bad sequence replaced by U+FFFD.
std::string canonicalJsonText(const nlohmann::json& value);

}  // namespace fivebar
