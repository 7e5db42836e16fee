#include "core/params/param_json.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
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

/// An iterator over the text that records how far the parser has read (nlohmann's SAX events
/// carry no position; the lexer reads one character at a time through this iterator, so at each
/// event `*mark` is just past the token the event is about).
class MarkingIterator {
 public:
  using iterator_category = std::forward_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  MarkingIterator(const char* p, const char** mark) : p_(p), mark_(mark) {}
  reference operator*() const { return *p_; }
  MarkingIterator& operator++() {
    *mark_ = ++p_;
    return *this;
  }
  MarkingIterator operator++(int) {
    MarkingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const MarkingIterator& o) const { return p_ == o.p_; }
  bool operator!=(const MarkingIterator& o) const { return p_ != o.p_; }

 private:
  const char* p_;
  const char** mark_;
};

/// The reader's DOM builder: nlohmann's SAX parser (iterative) drives it, and the tree is built
/// here on an explicit stack, so that the nesting bound and duplicate keys are checked before
/// the tree gets deep or a value is overwritten, and every error knows the dotted path of the
/// value ("controller.Ts", "scenario.segments[0].duration") and where the parser was. Nothing
/// here recurses on the input's depth.
class TreeSax final : public nlohmann::json_sax<json> {
 public:
  TreeSax(const std::string& text, const std::string& source, const char** mark)
      : text_(text), source_(source), mark_(mark) {}

  bool null() override { return add(json(nullptr)); }
  bool boolean(bool b) override { return add(json(b)); }
  bool number_integer(number_integer_t v) override { return add(json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return add(json(v)); }
  bool number_float(number_float_t v, const string_t&) override { return add(json(v)); }
  bool string(string_t& v) override { return add(json(std::move(v))); }
  bool binary(binary_t&) override { return add(json(nullptr)); }  // not produced by JSON text
  bool start_object(std::size_t) override { return push(json::object(), false); }
  bool key(string_t& k) override {
    Frame& f = stack_.back();
    if (f.value.contains(k)) {
      const std::string field = shortText(joined(path(), shortText(k)), 200);
      throw ParamError(field.empty() ? source_ : field, "each key once in an object",
                       "a second \"" + shortText(k) + "\"",
                       "in " + source_ + " at " + here() + "; JSON would keep only the last");
    }
    f.key = std::move(k);
    return true;
  }
  bool end_object() override { return pop(); }
  bool start_array(std::size_t) override { return push(json::array(), true); }
  bool end_array() override { return pop(); }
  bool parse_error(std::size_t byte, const std::string& token,
                   const nlohmann::detail::exception& e) override {
    const std::string at = lineCol(text_, byte > 0 ? byte - 1 : 0);
    if (e.id == 406) {  // a number beyond the range of a double: name its field
      const std::string field = shortText(slotPath(), 200);
      throw ParamError(field.empty() ? source_ : field, "a finite number", shortText(token),
                       "in " + source_ + " at " + at);
    }
    std::string msg = e.what();
    const auto p = msg.find("]: ");
    msg = p == std::string::npos ? msg : msg.substr(p + 3);
    throw ParamError(source_, "valid JSON", "a syntax error at " + at,
                     msg.size() > 200 ? msg.substr(0, 200) + "..." : msg);
  }

  json take() { return std::move(root_); }

 private:
  struct Frame {
    json value;
    bool array = false;
    std::string key;  ///< objects: the current key
  };

  /// Where the parser is: the last character it read.
  std::string here() const {
    const auto read = static_cast<size_t>(*mark_ - text_.data());
    return lineCol(text_, read > 0 ? read - 1 : 0);
  }

  static std::string joined(const std::string& a, const std::string& key) {
    return a.empty() ? key : a + "." + key;
  }
  /// Dotted path of the container on top of the stack.
  std::string path() const {
    std::string p;
    for (size_t i = 0; i + 1 < stack_.size(); ++i) p = slotOf(p, stack_[i]);
    return p;
  }
  static std::string slotOf(const std::string& p, const Frame& f) {
    if (f.array) return p + "[" + std::to_string(f.value.size()) + "]";
    return joined(p, shortText(f.key));
  }
  /// Dotted path of the value being read.
  std::string slotPath() const { return stack_.empty() ? "" : slotOf(path(), stack_.back()); }

  bool push(json v, bool array) {
    if (stack_.size() >= kMaxParamJsonDepth) {
      const std::string field = shortText(slotPath(), 200);
      throw ParamError(
          field.empty() ? source_ : field,
          "a nesting of at most " + std::to_string(kMaxParamJsonDepth) + " arrays and objects",
          "a deeper one", "in " + source_ + " at " + here());
    }
    stack_.push_back(Frame{std::move(v), array, {}});
    return true;
  }
  bool pop() {
    json v = std::move(stack_.back().value);
    stack_.pop_back();
    return add(std::move(v));
  }
  bool add(json v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return true;
    }
    Frame& f = stack_.back();
    if (f.array)
      f.value.push_back(std::move(v));
    else
      f.value[f.key] = std::move(v);
    return true;
  }

  const std::string& text_;
  const std::string& source_;
  const char** mark_;
  std::vector<Frame> stack_;
  json root_;
};

}  // namespace

json parseJsonText(const std::string& text, const std::string& source) {
  const char* mark = text.data();
  TreeSax sax(text, source, &mark);
  const MarkingIterator first(text.data(), &mark), last(text.data() + text.size(), &mark);
  json::sax_parse(first, last, &sax);
  return sax.take();
}

void rethrowInSource(const ParamError& e, const std::string& source) {
  const std::string in = "in " + source;
  if (e.field().rfind(source, 0) == 0 || e.detail().find(in) != std::string::npos) throw e;
  throw ParamError(e.field(), e.bound(), e.value(),
                   e.detail().empty() ? in : e.detail() + "; " + in);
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
      // An empty key is named as its JSON text, so that the field is never empty.
      throw ParamError(prefix + (it.key().empty() ? std::string("\"\"") : shortText(it.key())),
                       "a known field (" + list + ")", "unknown field " + show(json(it.key())));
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

std::string shortText(const std::string& s, std::size_t max) {
  return s.size() > max ? s.substr(0, max) + "..." : s;
}

std::string shortJson(const json& v) {
  return show(v);
}

ParamSet paramsFromText(const std::string& text, const std::string& source) {
  try {
    return paramsFromJson(parseJsonText(text, source));
  } catch (const ParamError& e) {
    rethrowInSource(e, source);
  }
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
  // The file's fields against the same bounds as a set's own scenario (speed_factor, start,
  // every segment's fields): the rest of p is the defaults, valid.
  try {
    validate(p);
  } catch (const ParamError& e) {
    const std::string f = e.field();
    const std::string own = f.rfind("scenario.", 0) == 0 ? f.substr(9) : f;
    throw ParamError(source + ": " + own, e.bound(), e.value(), e.detail());
  }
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
