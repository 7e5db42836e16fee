#include "core/params/param_diff.hpp"

#include <set>

namespace fivebar {

namespace {

using nlohmann::json;

bool sameNumber(const json& a, const json& b) {
  return a.is_number() && b.is_number() && a.get<double>() == b.get<double>() &&
         // integers beyond 2^53 compare exactly
         (!(a.is_number_integer() && b.is_number_integer()) || a == b);
}

void walk(const std::string& path, const json& a, const json& b, std::vector<JsonDifference>& out) {
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
    for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
    for (const std::string& k : keys) {
      const std::string p = path.empty() ? k : path + "." + k;
      const auto ia = a.find(k), ib = b.find(k);
      if (ia == a.end()) {
        out.push_back({p, json(json::value_t::discarded), *ib});
      } else if (ib == b.end()) {
        out.push_back({p, *ia, json(json::value_t::discarded)});
      } else {
        walk(p, *ia, *ib, out);
      }
    }
    return;
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (size_t i = 0; i < a.size(); ++i)
      walk(path + "[" + std::to_string(i) + "]", a[i], b[i], out);
    return;
  }
  if (sameNumber(a, b)) return;
  if (a.is_number() && b.is_number()) {
    out.push_back({path, a, b});
    return;
  }
  if (a != b) out.push_back({path, a, b});
}

}  // namespace

std::vector<JsonDifference> diffJson(const json& before, const json& after) {
  std::vector<JsonDifference> out;
  walk("", before, after, out);
  return out;
}

std::string diffValueText(const json& value) {
  if (value.is_discarded()) return "(absent)";
  return value.dump();
}

}  // namespace fivebar
