#include "core/link/json_text.hpp"

#include <cmath>
#include <set>
#include <vector>

#include "core/common/canonical_json_text.hpp"

namespace fivebar::link {

namespace {

using Json = nlohmann::json;

/// SAX pass that checks what the DOM parser lets through: duplicate keys, depth, finiteness.
class StrictChecker {
 public:
  std::string problem;

  bool null() { return true; }
  bool boolean(bool) { return true; }
  bool number_integer(Json::number_integer_t) { return true; }
  bool number_unsigned(Json::number_unsigned_t) { return true; }
  bool number_float(Json::number_float_t value, const Json::string_t& text) {
    if (!std::isfinite(value)) {
      problem = "expected a number within the range of a double, got " + text;
      return false;
    }
    return true;
  }
  bool string(Json::string_t&) { return true; }
  bool binary(Json::binary_t&) { return true; }
  bool start_object(std::size_t) {
    keys_.emplace_back();
    isObject_.push_back(true);
    return checkDepth();
  }
  bool key(Json::string_t& key) {
    if (!keys_.back().insert(key).second) {
      problem = "expected unique keys in every object, got \"" + key + "\" twice";
      return false;
    }
    return true;
  }
  bool end_object() {
    keys_.pop_back();
    isObject_.pop_back();
    return true;
  }
  bool start_array(std::size_t) {
    isObject_.push_back(false);
    return checkDepth();
  }
  bool end_array() {
    isObject_.pop_back();
    return true;
  }
  bool parse_error(std::size_t position, const std::string& lastToken,
                   const nlohmann::detail::exception& e) {
    if (e.id == 406) {  // out_of_range.406: a number literal beyond the range of a double
      problem = "expected a number within the range of a double, got " + lastToken;
    } else {
      problem = "expected well-formed JSON, got a syntax error at byte " +
                std::to_string(position) + " (" + e.what() + ")";
    }
    return false;
  }

 private:
  bool checkDepth() {
    if (isObject_.size() > kMaxJsonDepth) {
      problem = "expected nesting at most " + std::to_string(kMaxJsonDepth) + " deep, got more";
      return false;
    }
    return true;
  }

  std::vector<std::set<std::string>> keys_;
  std::vector<bool> isObject_;
};

LinkError badPayload(std::string_view what, const std::string& problem) {
  return LinkError{ErrorCode::kBadPayload, std::string(what) + ": " + problem};
}

}  // namespace

Decoded<Json> parseJsonStrict(std::string_view text, std::string_view what) {
  try {
    StrictChecker checker;
    if (!Json::sax_parse(text.begin(), text.end(), &checker)) {
      return badPayload(what,
                        checker.problem.empty() ? "expected well-formed JSON" : checker.problem);
    }
    Json value = Json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
    if (value.is_discarded()) {
      return badPayload(what, "expected well-formed JSON, got text the parser discarded");
    }
    return value;
  } catch (const std::exception& e) {
    return badPayload(what, std::string("expected well-formed JSON, got ") + e.what());
  }
}

Decoded<Json> parseJsonObject(std::string_view text, std::string_view what) {
  Decoded<Json> parsed = parseJsonStrict(text, what);
  if (parsed && !parsed.value().is_object()) {
    return badPayload(what,
                      std::string("expected a JSON object, got ") + parsed.value().type_name());
  }
  return parsed;
}

std::string dumpJson(const Json& value) {
  return canonicalJsonText(value);
}

}  // namespace fivebar::link
