#include "core/common/utf8.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>

namespace fivebar {

namespace {

/// Length of the well-formed UTF-8 character at text[i], or 0 if none starts there.
std::size_t validCharLength(std::string_view text, std::size_t i) {
  const auto b0 = static_cast<std::uint8_t>(text[i]);
  if (b0 < 0x80) return 1;
  std::size_t length = 0;
  std::uint32_t lowest = 0;
  std::uint32_t cp = 0;
  if ((b0 & 0xE0) == 0xC0) {
    length = 2;
    lowest = 0x80;
    cp = b0 & 0x1Fu;
  } else if ((b0 & 0xF0) == 0xE0) {
    length = 3;
    lowest = 0x800;
    cp = b0 & 0x0Fu;
  } else if ((b0 & 0xF8) == 0xF0) {
    length = 4;
    lowest = 0x10000;
    cp = b0 & 0x07u;
  } else {
    return 0;
  }
  if (text.size() - i < length) return 0;
  for (std::size_t k = 1; k < length; ++k) {
    const auto b = static_cast<std::uint8_t>(text[i + k]);
    if ((b & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b & 0x3Fu);
  }
  if (cp < lowest || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return length;
}

}  // namespace

std::string toValidUtf8(std::string_view text, std::size_t maxBytes) {
  static constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD
  std::string out;
  out.reserve(std::min(text.size(), maxBytes));
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t n = validCharLength(text, i);
    if (n > 0) {
      if (out.size() + n > maxBytes) break;
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    if (out.size() + kReplacement.size() > maxBytes) break;
    out.append(kReplacement);
    // Skip the maximal invalid subsequence: the lead byte and the continuation bytes after it.
    ++i;
    while (i < text.size() && (static_cast<std::uint8_t>(text[i]) & 0xC0) == 0x80) ++i;
  }
  return out;
}

bool isValidUtf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t n = validCharLength(text, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

std::string toPrintableText(std::string_view text, bool keepNewlines) {
  const std::string valid = toValidUtf8(text);
  std::string out;
  out.reserve(valid.size());
  char buf[8];
  for (std::size_t i = 0; i < valid.size(); ++i) {
    const auto c = static_cast<std::uint8_t>(valid[i]);
    if (keepNewlines && (c == '\n' || c == '\t')) {
      out.push_back(static_cast<char>(c));
    } else if (c < 0x20 || c == 0x7F) {
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out.append(buf);
    } else if (c == 0xC2 && i + 1 < valid.size() &&
               static_cast<std::uint8_t>(valid[i + 1]) >= 0x80 &&
               static_cast<std::uint8_t>(valid[i + 1]) <= 0x9F) {
      // Valid UTF-8 here: C2 80..C2 9F is exactly U+0080..U+009F.
      std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<std::uint8_t>(valid[i + 1]));
      out.append(buf);
      ++i;
    } else {
      out.push_back(static_cast<char>(c));
    }
  }
  return out;
}

}  // namespace fivebar
