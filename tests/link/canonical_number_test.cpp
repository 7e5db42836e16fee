// Canonical JSON numbers (docs/link-protocol.md 8.5) against a reference written here from the
// spec alone: the shortest digits by trying printf precisions 1..17 until strtod reads the
// value back, laid out by the spec's rule for 0.D x 10^n. The hash of sets with awkward
// decimals (335.27149, which Grisu2 printed as 335.27148999999997) is checked the same way.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/common/canonical_json_text.hpp"
#include "core/common/sha256.hpp"
#include "core/link/canonical_json.hpp"
#include "core/params/param_json.hpp"

namespace fivebar {
namespace {

/// The spec's printing of a finite binary64, computed independently of the code under test.
std::string referenceNumber(double v) {
  if (v == 0) return std::signbit(v) ? "-0.0" : "0.0";
  char buf[64];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*e", p - 1, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  // buf = [-]d.ddde[+-]X..: split into sign, digit string D (trailing zeros dropped) and n.
  std::string s(buf), sign, digits;
  if (s[0] == '-') {
    sign = "-";
    s.erase(0, 1);
  }
  const std::size_t e = s.find('e');
  for (std::size_t i = 0; i < e; ++i)
    if (s[i] != '.') digits += s[i];
  while (digits.size() > 1 && digits.back() == '0') digits.pop_back();
  const long n = std::strtol(s.c_str() + e + 1, nullptr, 10) + 1;
  const long k = static_cast<long>(digits.size());
  std::string out = sign;
  if (n > -4 && n <= 15) {
    if (n <= 0) {
      out += "0." + std::string(static_cast<std::size_t>(-n), '0') + digits;
    } else if (k <= n) {
      out += digits + std::string(static_cast<std::size_t>(n - k), '0') + ".0";
    } else {
      out += digits.substr(0, static_cast<std::size_t>(n)) + "." +
             digits.substr(static_cast<std::size_t>(n));
    }
  } else {
    out += digits.substr(0, 1);
    if (k > 1) out += "." + digits.substr(1);
    const long x = n - 1;
    char ex[32];
    std::snprintf(ex, sizeof ex, "e%c%02ld", x < 0 ? '-' : '+', std::labs(x));
    out += ex;
  }
  return out;
}

/// The canonical text of a JSON value built with referenceNumber (keys sorted as bytes).
std::string referenceText(const nlohmann::json& v) {
  if (v.is_object()) {
    std::map<std::string, const nlohmann::json*> sorted;  // std::string compares as unsigned bytes
    for (auto it = v.begin(); it != v.end(); ++it) sorted[it.key()] = &it.value();
    std::string out = "{";
    for (const auto& [k, e] : sorted)
      out += (out.size() > 1 ? "," : "") + nlohmann::json(k).dump() + ":" + referenceText(*e);
    return out + "}";
  }
  if (v.is_array()) {
    std::string out = "[";
    for (const auto& e : v) out += (out.size() > 1 ? "," : "") + referenceText(e);
    return out + "]";
  }
  if (v.is_number_float()) return referenceNumber(v.get<double>());
  return v.dump();
}

TEST(CanonicalNumber, SpecExamples) {
  EXPECT_EQ(canonicalNumber(120.0), "120.0");
  EXPECT_EQ(canonicalNumber(0.00025), "0.00025");
  EXPECT_EQ(canonicalNumber(123456789012345.6), "123456789012345.6");
  EXPECT_EQ(canonicalNumber(-0.0), "-0.0");
  EXPECT_EQ(canonicalNumber(1e-5), "1e-05");
  EXPECT_EQ(canonicalNumber(1e15), "1e+15");
  EXPECT_EQ(canonicalNumber(1.234567890123456e15), "1.234567890123456e+15");
  EXPECT_EQ(canonicalNumber(0.0001), "0.0001");
  EXPECT_EQ(canonicalNumber(1e100), "1e+100");
  EXPECT_EQ(canonicalNumber(-2.5e-300), "-2.5e-300");
  EXPECT_EQ(canonicalNumber(5e-324), "5e-324");
  EXPECT_EQ(canonicalNumber(1.7976931348623157e308), "1.7976931348623157e+308");
  EXPECT_EQ(canonicalNumber(335.27149), "335.27149");  // Grisu2: 335.27148999999997
  // Integers stay integers; -0 written as an integer prints 0; a float stays a float.
  EXPECT_EQ(
      link::canonicalJson("[-0, 0, 7, -7, 18446744073709551615, -9223372036854775808]").value(),
      "[0,0,7,-7,18446744073709551615,-9223372036854775808]");
  EXPECT_EQ(link::canonicalJson("[7.0, 7e0, 1E2, 18446744073709551616]").value(),
            "[7.0,7.0,100.0,1.8446744073709552e+19]");
}

TEST(CanonicalNumber, ShortDecimalsPrintAsWritten) {
  // 30 000 random short decimals (1..6 integer digits, 1..6 fraction digits): each is its own
  // shortest round-trip form, so the canonical text is the decimal as written (normalised).
  std::mt19937_64 rng(20261217);
  int grisuDiffers = 0;
  for (int i = 0; i < 30000; ++i) {
    const int intDigits = 1 + static_cast<int>(rng() % 6),
              fracDigits = 1 + static_cast<int>(rng() % 6);
    std::string text = std::to_string(1 + rng() % 9);
    for (int d = 1; d < intDigits; ++d) text += static_cast<char>('0' + rng() % 10);
    text += '.';
    for (int d = 0; d < fracDigits; ++d) text += static_cast<char>('0' + rng() % 10);
    text[text.size() - 1] = static_cast<char>('1' + rng() % 9);  // no trailing zero
    if (rng() % 2) text = "-" + text;
    const double v = std::strtod(text.c_str(), nullptr);
    ASSERT_EQ(canonicalNumber(v), text);
    ASSERT_EQ(referenceNumber(v), text);
    ASSERT_EQ(link::canonicalJson(text).value(), text);
    if (nlohmann::json(v).dump() != text) ++grisuDiffers;
  }
  std::printf("nlohmann's Grisu2 printed %d of 30000 short decimals with more digits\n",
              grisuDiffers);
}

TEST(CanonicalNumber, EqualsTheReferenceOnRandomDoubles) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 40000; ++i) {
    double v;
    const std::uint64_t bits = rng();
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string c = canonicalNumber(v);
    ASSERT_EQ(c, referenceNumber(v)) << bits;
    ASSERT_EQ(std::strtod(c.c_str(), nullptr), v) << c;
    // Wherever Grisu2 found as few digits (not always the nearest ones), the layout (sign,
    // point, exponent) is the one used before.
    const std::string before = nlohmann::json(v).dump();
    if (before.size() == c.size()) {
      ASSERT_EQ(
          c.substr(c.find('e') == std::string::npos ? c.size() : c.find('e')),
          before.substr(before.find('e') == std::string::npos ? before.size() : before.find('e')));
      ASSERT_EQ(c.find('.'), before.find('.'));
      ASSERT_EQ(c[0] == '-', before[0] == '-');
    }
  }
  // Values of every magnitude around the plain/exponent boundaries.
  for (int x = -330; x <= 310; ++x)
    for (double m : {1.0, 1.5, 3.3527149, 9.999999999999999}) {
      const double v = m * std::pow(10.0, x);
      if (std::isfinite(v) && v != 0) {
        ASSERT_EQ(canonicalNumber(v), referenceNumber(v)) << v;
      }
    }
}

TEST(CanonicalNumber, HashOfSetsWithAwkwardDecimals) {
  const std::string sent =
      R"({"controller": {"D": 0.70710678118654752}, "anti_windup": {"T1": 0.0071, "T2": 0.00175},
          "saturation": {"u_max": [335.27149, 24.999999999999996]}, "x": [1e21, 1e-7, -0.0]})";
  const nlohmann::json parsed = nlohmann::json::parse(sent);
  const std::string reference = referenceText(parsed);
  EXPECT_NE(reference.find("335.27149,"), std::string::npos) << reference;
  EXPECT_EQ(link::canonicalJson(sent).value(), reference);
  EXPECT_EQ(link::parameterSetHash(sent).value(), sha256Hex(reference));
  // A parameter set's own hash (exports, the controller's start set) is the same bytes.
  ParamSet p;
  p.saturation.u_max = {335.27149, 12.34567};
  p.anti_windup.T1 = 0.0071;
  p.robot.tau_max = {19.99, 7.77};
  p.scenario.speed_factor = 0.3;
  const std::string ref = referenceText(toJson(p));
  EXPECT_EQ(canonicalText(p), ref);
  EXPECT_EQ(paramsHash(p), sha256Hex(ref));
  EXPECT_EQ(link::parameterSetHash(toJson(p).dump(2)).value(), paramsHash(p));
}

}  // namespace
}  // namespace fivebar
