#pragma once
// UTF-8 validation of the text fields of the link protocol (names, error and BYE texts).

#include <string_view>

namespace fivebar {

/// True if `text` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, no code
/// points above U+10FFFF).
bool isValidUtf8(std::string_view text);

}  // namespace fivebar
