#include "core/params/param_json.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "core/common/canonical_json_text.hpp"
#include "core/common/error.hpp"
#include "core/common/sha256.hpp"
#include "core/params/schema_rows.hpp"

namespace fivebar {
namespace {

using nlohmann::json;
using schema_detail::paramRows;
using schema_detail::readJson;
using schema_detail::Row;
using schema_detail::show;

std::string lineCol(const std::string& text, size_t byte) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else
      ++col;
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

/// A SAX pass that only tracks the dotted path of the value being read ("controller.Ts",
/// "scenario.segments[0].duration") and where the parser stopped. nlohmann reports a number
/// beyond the range of a double ("1e999", json::out_of_range 406) with neither field nor
/// position; this pass recovers both so that the error can name the field.
class PathSax final : public nlohmann::json_sax<json> {
 public:
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return push(false); }
  bool key(string_t& k) override {
    stack_.back().key = k;
    return true;
  }
  bool end_object() override { return pop(); }
  bool start_array(std::size_t) override { return push(true); }
  bool end_array() override { return pop(); }
  bool parse_error(std::size_t byte, const std::string& token, const json::exception&) override {
    byte_ = byte;
    token_ = token;
    return false;
  }
  std::string path() const {
    std::string p;
    for (const Frame& f : stack_) {
      if (f.array)
        p += "[" + std::to_string(f.count) + "]";
      else
        p += (p.empty() ? "" : ".") + f.key;
    }
    return p;
  }
  std::size_t byte() const { return byte_; }
  const std::string& token() const { return token_; }

 private:
  struct Frame {
    bool array = false;
    std::size_t count = 0;  ///< arrays: elements completed (= index of the current one)
    std::string key;        ///< objects: the current key
  };
  bool value() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().count;
    return true;
  }
  bool push(bool array) {
    stack_.push_back(Frame{array, 0, {}});
    return true;
  }
  bool pop() {
    stack_.pop_back();
    return value();
  }
  std::vector<Frame> stack_;
  std::size_t byte_ = 0;
  std::string token_;
};

}  // namespace

json parseJsonText(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    std::string msg = e.what();
    const auto p = msg.find("]: ");
    throw ParamError(source, "valid JSON",
                     "a syntax error at " + lineCol(text, e.byte > 0 ? e.byte - 1 : 0),
                     p == std::string::npos ? msg : msg.substr(p + 3));
  } catch (const json::out_of_range&) {
    // A number too large for a double: name its field (JSON cannot hold inf or NaN).
    PathSax sax;
    json::sax_parse(text, &sax);
    const std::string field = sax.path();
    throw ParamError(field.empty() ? source : field, "a finite number", sax.token(),
                     "in " + source + " at " + lineCol(text, sax.byte() > 0 ? sax.byte() - 1 : 0));
  }
}

namespace {

/// The object keys of the schema below `prefix` ("" for the top level, "plant." for plant), in
/// the order the rows first name them.
std::vector<std::string> childKeys(const std::string& prefix) {
  std::vector<std::string> keys;
  for (const Row<ParamSet>& r : paramRows()) {
    if (r.path.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = r.path.substr(prefix.size());
    const std::string key = rest.substr(0, rest.find('.'));
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  }
  return keys;
}

const Row<ParamSet>* rowOf(const std::string& path) {
  for (const Row<ParamSet>& r : paramRows())
    if (r.path == path) return &r;
  return nullptr;
}

void refuseUnknown(const json& j, const std::string& prefix,
                   const std::vector<std::string>& known) {
  for (auto it = j.begin(); it != j.end(); ++it)
    if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw ParamError(prefix + it.key(), "a known field (" + list + ")",
                       "unknown field " + show(json(it.key())));
    }
}

/// Reads the object j at `prefix` through the rows: each key in the schema's order (a field is
/// type-checked and stored, a nested object read the same way), then unknown keys are refused.
/// The recursion follows the schema's depth (at most three levels), never the input's.
void readObject(const json& j, const std::string& prefix, ParamSet& p,
                std::vector<std::string> extra = {}) {
  const std::string field = prefix.empty() ? "(top level)" : prefix.substr(0, prefix.size() - 1);
  if (!j.is_object()) throw ParamError(field, "an object", show(j));
  std::vector<std::string> known = extra;
  for (const std::string& key : childKeys(prefix)) {
    known.push_back(key);
    const auto it = j.find(key);
    if (it == j.end()) continue;
    if (const Row<ParamSet>* r = rowOf(prefix + key))
      r->set(p, readJson(*r, *it, prefix + key));
    else
      readObject(*it, prefix + key + ".", p);
  }
  refuseUnknown(j, prefix, known);
}

void setPath(json& j, const std::string& path, json v) {
  json* at = &j;
  size_t start = 0;
  for (size_t dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1)
    at = &(*at)[path.substr(start, dot - start)];
  (*at)[path.substr(start)] = std::move(v);
}

}  // namespace

json toJson(const ParamSet& p) {
  json j{{"format", "fivebar-params"}, {"version", p.version}};
  for (const Row<ParamSet>& r : paramRows())
    if (r.written(p)) setPath(j, r.path, r.get(p));
  return j;
}

ParamSet paramsFromJson(const json& j) {
  ParamSet p = readParamsJson(j);
  validate(p);
  return p;
}

ParamSet readParamsJson(const json& j) {
  ParamSet p;
  if (!j.is_object()) throw ParamError("(top level)", "an object", show(j));
  if (const auto f = j.find("format"); f != j.end()) {
    if (!f->is_string()) throw ParamError("format", "a string", show(*f));
    if (*f != "fivebar-params") throw ParamError("format", "\"fivebar-params\"", show(*f));
  }
  if (const auto v = j.find("version"); v != j.end()) {
    if (!v->is_number_integer()) throw ParamError("version", "an integer", show(*v));
    if (*v != kParamFormatVersion)
      throw ParamError("version", std::to_string(kParamFormatVersion), show(*v),
                       "this build reads format version " + std::to_string(kParamFormatVersion));
  }
  readObject(j, "", p, {"format", "version"});
  return p;
}

std::string shortJson(const json& v) {
  return show(v);
}

ParamSet paramsFromText(const std::string& text, const std::string& source) {
  return paramsFromJson(parseJsonText(text, source));
}

std::string canonicalText(const ParamSet& p) {
  // The link's canonical text (docs/link-protocol.md 8.5), so that a set's hash is the same
  // whether the controller or an export computes it.
  return canonicalJsonText(toJson(p));
}
std::string paramsHash(const ParamSet& p) {
  return sha256Hex(canonicalText(p));
}

ScenarioParams scenarioFromJson(const json& j, const std::string& source) {
  if (!j.is_object()) throw ParamError(source, "a scenario object", show(j));
  if (const auto f = j.find("format"); f != j.end() && *f != "fivebar-scenario")
    throw ParamError(source + ": format", "\"fivebar-scenario\"", show(*f));
  if (const auto v = j.find("version"); v != j.end() && *v != kScenarioFormatVersion)
    throw ParamError(source + ": version", std::to_string(kScenarioFormatVersion), show(*v));
  for (const char* k : {"name", "description"})
    if (const auto v = j.find(k); v != j.end() && !v->is_string())
      throw ParamError(source + ": " + k, "a string", show(*v));
  ScenarioParams s;
  s.builtin = ScenarioKind::Custom;
  ParamSet p;
  p.scenario = s;
  std::vector<std::string> known{"format", "version", "name", "description"};
  try {
    // The scenario rows that a scenario file holds, read as the parameter set reads them.
    for (const char* k : {"start", "segments", "speed_factor"}) {
      known.push_back(k);
      const Row<ParamSet>& r = *rowOf(std::string("scenario.") + k);
      if (const auto it = j.find(k); it != j.end()) r.set(p, readJson(r, *it, k));
    }
    refuseUnknown(j, "", known);
  } catch (const ParamError& e) {
    throw ParamError(source + ": " + e.field(), e.bound(), e.value());
  }
  if (p.scenario.segments.empty())
    throw ParamError(source + ": segments", "at least one segment", "none");
  const FieldSpec& sf = *rowOf("scenario.speed_factor");
  if (!sf.inBounds(p.scenario.speed_factor))
    throw ParamError(source + ": speed_factor", sf.boundText(),
                     numberText(p.scenario.speed_factor));
  return p.scenario;
}

json scenarioToJson(const ScenarioParams& s) {
  ParamSet p;
  p.scenario = s;
  return {{"format", "fivebar-scenario"},
          {"version", kScenarioFormatVersion},
          {"start", rowOf("scenario.start")->get(p)},
          {"segments", rowOf("scenario.segments")->get(p)},
          {"speed_factor", s.speed_factor}};
}

}  // namespace fivebar
