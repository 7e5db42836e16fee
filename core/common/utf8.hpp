#pragma once
// UTF-8 validation of the text fields of the link protocol (names, error and BYE texts).

#include <cstddef>
#include <string>
#include <string_view>

namespace fivebar {

/// True if `text` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, no code
/// points above U+10FFFF).
bool isValidUtf8(std::string_view text);

/// `text` made well-formed UTF-8: each maximal invalid subsequence (an unexpected byte, a
/// truncated, overlong or surrogate sequence, a code point above U+10FFFF) is replaced by
/// U+FFFD, and the result is cut at a character boundary to at most maxBytes bytes (no
/// character is split). Valid text within the bound comes back unchanged. Never throws except
/// std::bad_alloc.
std::string toValidUtf8(std::string_view text, std::size_t maxBytes = std::string::npos);

/// toValidUtf8(text) made safe to print on a terminal: every C0 control character (U+0000..U+001F,
/// except a newline and a tab when keepNewlines), DEL and every C1 control character
/// (U+0080..U+009F: CSI and the other escapes a terminal obeys) is written as \xNN or \uNNNN,
/// so that a file's text cannot move the cursor, retitle the window or clear the screen.
std::string toPrintableText(std::string_view text, bool keepNewlines = false);

}  // namespace fivebar
