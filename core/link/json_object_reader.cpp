#include "core/link/json_object_reader.hpp"

#include <cmath>

#include "core/link/json_text.hpp"

namespace fivebar::link {

JsonObjectReader::JsonObjectReader(const nlohmann::json& object, std::string what)
    : object_(object), what_(std::move(what)) {}

void JsonObjectReader::fail(const char* key, const std::string& problem) {
  if (!error_) {
    error_ = LinkError{ErrorCode::kBadPayload, what_ + ": field '" + key + "' " + problem};
  }
}

std::string JsonObjectReader::describe(const nlohmann::json& value) {
  std::string text = dumpJson(value);
  if (text.size() > 40) {
    text = text.substr(0, 37) + "...";
  }
  return std::string(value.type_name()) + " " + text;
}

const nlohmann::json* JsonObjectReader::member(const char* key, bool optional) {
  if (error_) {
    return nullptr;
  }
  const auto it = object_.find(key);
  if (it == object_.end()) {
    if (!optional) {
      fail(key, "expected, got nothing (the field is missing)");
    }
    return nullptr;
  }
  return &*it;
}

bool JsonObjectReader::text(const char* key, std::string& out, std::size_t minBytes,
                            std::size_t maxBytes, bool optional) {
  const nlohmann::json* v = member(key, optional);
  if (v == nullptr) {
    return ok();
  }
  if (!v->is_string()) {
    fail(key, "expected a string, got " + describe(*v));
    return false;
  }
  const auto& s = v->get_ref<const std::string&>();
  if (s.size() < minBytes || s.size() > maxBytes) {
    fail(key, "expected a string of " + std::to_string(minBytes) + ".." + std::to_string(maxBytes) +
                  " bytes, got " + std::to_string(s.size()) + " bytes");
    return false;
  }
  out = s;
  return true;
}

bool JsonObjectReader::integer(const char* key, std::uint64_t& out, std::uint64_t min,
                               std::uint64_t max, bool optional) {
  const nlohmann::json* v = member(key, optional);
  if (v == nullptr) {
    return ok();
  }
  std::string range = "[";
  range += std::to_string(min);
  range += ", ";
  range += std::to_string(max);
  range += "]";
  if (!v->is_number_integer()) {
    fail(key, "expected an integer in " + range + ", got " + describe(*v));
    return false;
  }
  if (!v->is_number_unsigned() || v->get<std::uint64_t>() < min || v->get<std::uint64_t>() > max) {
    fail(key, "expected an integer in " + range + ", got " + dumpJson(*v));
    return false;
  }
  out = v->get<std::uint64_t>();
  return true;
}

bool JsonObjectReader::positiveNumber(const char* key, double& out) {
  const nlohmann::json* v = member(key, false);
  if (v == nullptr) {
    return false;
  }
  if (!v->is_number()) {
    fail(key, "expected a positive number, got " + describe(*v));
    return false;
  }
  const double d = v->get<double>();
  if (!std::isfinite(d) || d <= 0.0) {
    fail(key, "expected a positive number, got " + dumpJson(*v));
    return false;
  }
  out = d;
  return true;
}

bool JsonObjectReader::textArray(const char* key, std::vector<std::string>& out,
                                 std::size_t maxItems, std::size_t minBytes, std::size_t maxBytes) {
  const nlohmann::json* v = member(key, false);
  if (v == nullptr) {
    return false;
  }
  if (!v->is_array() || v->size() > maxItems) {
    fail(key, "expected an array of at most " + std::to_string(maxItems) + " strings, got " +
                  (v->is_array() ? std::to_string(v->size()) + " items" : describe(*v)));
    return false;
  }
  std::vector<std::string> items;
  items.reserve(v->size());
  for (std::size_t i = 0; i < v->size(); ++i) {
    const nlohmann::json& item = (*v)[i];
    if (!item.is_string() || item.get_ref<const std::string&>().size() < minBytes ||
        item.get_ref<const std::string&>().size() > maxBytes) {
      fail(key, "expected item " + std::to_string(i) + " to be a string of " +
                    std::to_string(minBytes) + ".." + std::to_string(maxBytes) + " bytes, got " +
                    describe(item));
      return false;
    }
    items.push_back(item.get<std::string>());
  }
  out = std::move(items);
  return true;
}

bool JsonObjectReader::textMap(const char* key, std::map<std::string, std::string>& out,
                               std::size_t maxItems, std::size_t maxBytes) {
  const nlohmann::json* v = object(key);
  if (v == nullptr) {
    return false;
  }
  if (v->size() > maxItems) {
    fail(key, "expected at most " + std::to_string(maxItems) + " members, got " +
                  std::to_string(v->size()));
    return false;
  }
  std::map<std::string, std::string> items;
  for (const auto& [name, value] : v->items()) {
    if (name.size() > maxBytes || !value.is_string() ||
        value.get_ref<const std::string&>().size() > maxBytes) {
      fail(key, "expected member '" + name.substr(0, 40) + "' to be a string of at most " +
                    std::to_string(maxBytes) + " bytes under a key of at most as many, got " +
                    describe(value));
      return false;
    }
    items.emplace(name, value.get<std::string>());
  }
  out = std::move(items);
  return true;
}

const nlohmann::json* JsonObjectReader::object(const char* key) {
  const nlohmann::json* v = member(key, false);
  if (v != nullptr && !v->is_object()) {
    fail(key, "expected an object, got " + describe(*v));
    return nullptr;
  }
  return v;
}

const nlohmann::json* JsonObjectReader::any(const char* key) {
  return member(key, false);
}

}  // namespace fivebar::link
