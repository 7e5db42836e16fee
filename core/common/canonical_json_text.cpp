#include "core/common/canonical_json_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>

namespace fivebar {

namespace {

constexpr int kMinPlainExponent = -4;  // plain decimal when kMinPlainExponent < n <= 15
constexpr int kMaxPlainExponent = 15;

void appendExponent(std::string& out, int e) {
  out += e < 0 ? "e-" : "e+";
  const int a = std::abs(e);
  if (a < 10) out += '0';
  out += std::to_string(a);
}

void appendString(std::string& out, const std::string& s) {
  // nlohmann's escaping is exactly section 8.5's (\" \\ \b \f \n \r \t, other controls as
  // \u00xx in lowercase hex, nothing else), with U+FFFD for malformed UTF-8.
  out += nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void append(std::string& out, const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::object: {
      out += '{';
      bool first = true;
      // nlohmann's object_t is a std::map<std::string, ...>: keys in byte order.
      for (auto it = v.begin(); it != v.end(); ++it) {
        if (!first) out += ',';
        first = false;
        appendString(out, it.key());
        out += ':';
        append(out, it.value());
      }
      out += '}';
      return;
    }
    case nlohmann::json::value_t::array: {
      out += '[';
      bool first = true;
      for (const auto& e : v) {
        if (!first) out += ',';
        first = false;
        append(out, e);
      }
      out += ']';
      return;
    }
    case nlohmann::json::value_t::string:
      appendString(out, v.get_ref<const std::string&>());
      return;
    case nlohmann::json::value_t::boolean:
      out += v.get<bool>() ? "true" : "false";
      return;
    case nlohmann::json::value_t::number_integer:
      out += std::to_string(v.get<std::int64_t>());
      return;
    case nlohmann::json::value_t::number_unsigned:
      out += std::to_string(v.get<std::uint64_t>());
      return;
    case nlohmann::json::value_t::number_float:
      out += canonicalNumber(v.get<double>());
      return;
    default:  // null (and the binary and discarded values no parser returns)
      out += "null";
      return;
  }
}

}  // namespace

std::string canonicalNumber(double v) {
  if (!std::isfinite(v)) return "null";
  if (v == 0) return std::signbit(v) ? "-0.0" : "0.0";
  // Shortest round-trip digits in scientific form: [-]d[.ddd]e[+-]XX.
  char buf[64];
  const std::to_chars_result r =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  const std::string sci(buf, r.ptr);
  std::string out;
  std::size_t i = 0;
  if (sci[0] == '-') {
    out += '-';
    i = 1;
  }
  const std::size_t e = sci.find('e');
  std::string digits;
  for (std::size_t j = i; j < e; ++j)
    if (sci[j] != '.') digits += sci[j];
  const int k = static_cast<int>(digits.size());
  const int n = std::atoi(sci.c_str() + e + 1) + 1;  // value = 0.D x 10^n
  if (k <= n && n <= kMaxPlainExponent) {
    out += digits;
    out.append(static_cast<std::size_t>(n - k), '0');
    out += ".0";
  } else if (0 < n && n <= kMaxPlainExponent) {
    out += digits.substr(0, static_cast<std::size_t>(n));
    out += '.';
    out += digits.substr(static_cast<std::size_t>(n));
  } else if (kMinPlainExponent < n && n <= 0) {
    out += "0.";
    out.append(static_cast<std::size_t>(-n), '0');
    out += digits;
  } else {
    out += digits[0];
    if (k > 1) {
      out += '.';
      out += digits.substr(1);
    }
    appendExponent(out, n - 1);
  }
  return out;
}

std::string canonicalJsonText(const nlohmann::json& value) {
  std::string out;
  append(out, value);
  return out;
}

}  // namespace fivebar
