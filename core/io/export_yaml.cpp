// The ROS 2 parameter file (yaml export) and its reader.
//
// The emitter is hand-written: it writes block maps, one-line flow sequences of scalars and
// double-quoted strings, with each value's unit as a comment. Numbers: integers stay integers;
// doubles are written as the shortest text that reads back exactly, always with a '.' (ROS 2
// types a parameter by its text: "25" is an integer, "25.0" a double), so the file round-trips
// the parameter set bit for bit. yaml-cpp's emitter is not used: it writes the double 25.0 as
// "25", an integer to ROS 2, so every number would go through exactLiteral anyway.
// The reader is yaml-cpp (any YAML people write: comments, flow or block collections, plain or
// quoted strings), driven through its event interface, and typed strictly as ROS 2 does: a plain
// scalar is an integer, a double, true/false, or else a string; a quoted one is a string. It
// refuses what a parameter file cannot mean and yaml-cpp lets through: NaN and infinities,
// duplicate keys, anchors/aliases, several documents, nested sequences, more than kMaxDepth
// levels, scalars over kMaxScalar bytes. Errors name the parameter path and the line.
// ROS 2 parameters are scalars, arrays of one scalar type, or nested maps: the studio's nested
// arrays are flattened into parallel arrays (robot.A -> A.x/A.y, robot.masses -> masses.name,
// .body, .leg, .s, .m; scenario.segments -> segments.type, .to_x, ..., with 0.0 / "" where a
// field does not apply to a segment's type) and rebuilt on import.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include "core/common/error.hpp"
#include "core/common/utf8.hpp"
#include "core/io/export.hpp"
#include "core/io/export_detail.hpp"
#include "core/io/read_file.hpp"
#include "core/params/param_json.hpp"

namespace fivebar {

using export_detail::show;
using nlohmann::json;

namespace {

const char* const kNode = "fivebar_controller";

// ---- tree <-> ROS-shaped tree --------------------------------------------------------------

const std::vector<std::string> kMassKeys{"name", "body", "leg", "s", "m"};
const std::vector<std::string> kSegmentKeys{
    "type", "to_x", "to_y", "center_x", "center_y", "angle", "duration", "peak_accel", "profile"};

json rosify(json t) {
  if (t.contains("robot")) {
    json& r = t["robot"];
    if (r.contains("A")) {
      json x = json::array(), y = json::array();
      for (const json& pt : r["A"]) {
        x.push_back(pt.at(0));
        y.push_back(pt.at(1));
      }
      r["A"] = {{"x", x}, {"y", y}};
    }
    if (r.contains("masses")) {
      json par = json::object();
      for (const auto& k : kMassKeys) par[k] = json::array();
      for (const json& m : r["masses"])
        for (const auto& k : kMassKeys) par[k].push_back(m.at(k));
      r["masses"] = par;
    }
  }
  if (t.contains("scenario") && t["scenario"].contains("segments")) {
    json& sc = t["scenario"];
    if (sc["segments"].empty()) {
      sc.erase("segments");  // ROS 2 cannot type an empty array; absent reads back as none
    } else {
      json par = json::object();
      for (const auto& k : kSegmentKeys) par[k] = json::array();
      for (const json& s : sc["segments"]) {
        const auto num = [&](const char* k) { return s.contains(k) ? s.at(k) : json(0.0); };
        par["type"].push_back(s.at("type"));
        par["to_x"].push_back(s.contains("to") ? s.at("to").at(0) : json(0.0));
        par["to_y"].push_back(s.contains("to") ? s.at("to").at(1) : json(0.0));
        par["center_x"].push_back(s.contains("center") ? s.at("center").at(0) : json(0.0));
        par["center_y"].push_back(s.contains("center") ? s.at("center").at(1) : json(0.0));
        par["angle"].push_back(num("angle"));
        par["duration"].push_back(num("duration"));
        par["peak_accel"].push_back(num("peak_accel"));
        par["profile"].push_back(s.contains("profile") ? s.at("profile") : json(""));
      }
      sc["segments"] = par;
    }
  }
  return t;
}

/// Parallel arrays (a map of equal-length arrays, keys from `allowed`) -> array of objects.
json zip(const json& par, const std::string& path, const std::vector<std::string>& allowed) {
  if (!par.is_object()) throw ParamError(path, "a map of parallel arrays", show(par));
  std::string known, first;
  for (const auto& k : allowed) known += (known.empty() ? "" : ", ") + k;
  size_t n = 0;
  for (auto it = par.begin(); it != par.end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end())
      throw ParamError(path + "." + shortText(it.key()), "a known field (" + known + ")",
                       "unknown field \"" + shortText(it.key()) + "\"");
    if (!it.value().is_array())
      throw ParamError(path + "." + it.key(), "an array", show(it.value()));
    if (first.empty()) {
      first = it.key();
      n = it.value().size();
    } else if (it.value().size() != n) {
      throw ParamError(
          path + "." + it.key(),
          "an array of " + std::to_string(n) + " entries (as " + path + "." + first + ")",
          std::to_string(it.value().size()) + " entries");
    }
  }
  json out = json::array();
  for (size_t i = 0; i < n; ++i) {
    json o = json::object();
    for (auto it = par.begin(); it != par.end(); ++it) o[it.key()] = it.value()[i];
    out.push_back(o);
  }
  return out;
}

json segmentFromParallel(const json& z, size_t i, const std::string& path) {
  const std::string type =
      z.contains("type") && z.at("type").is_string() ? z.at("type").get<std::string>() : "line";
  const auto at = [&](const char* k) { return path + "." + k + "[" + std::to_string(i) + "]"; };
  // A field that does not apply to the segment's type must hold the filler the export writes.
  const auto unused = [&](const char* k, const json& filler, const std::string& why) {
    if (z.contains(k) && z.at(k) != filler &&
        !(filler.is_number() && z.at(k).is_number() && z.at(k).get<double>() == 0.0))
      throw ParamError(at(k), show(filler) + " (unused by " + why + ")", show(z.at(k)));
  };
  json s = json::object();
  if (z.contains("type")) s["type"] = z.at("type");
  const auto pairOf = [&](const char* kx, const char* ky, const char* name) {
    if (z.contains(kx) != z.contains(ky))
      throw ParamError(at(z.contains(kx) ? ky : kx),
                       "present (as " + std::string(z.contains(kx) ? kx : ky) + ")", "nothing");
    if (z.contains(kx)) s[name] = json::array({z.at(kx), z.at(ky)});
  };
  if (type == "line")
    pairOf("to_x", "to_y", "to");
  else {
    unused("to_x", 0.0, "a " + type + " segment");
    unused("to_y", 0.0, "a " + type + " segment");
  }
  if (type == "arc") {
    pairOf("center_x", "center_y", "center");
    if (z.contains("angle")) s["angle"] = z.at("angle");
  } else {
    unused("center_x", 0.0, "a " + type + " segment");
    unused("center_y", 0.0, "a " + type + " segment");
    unused("angle", 0.0, "a " + type + " segment");
  }
  // 0 is the export's "not given" (toJson writes duration and peak_accel only when > 0).
  if (z.contains("duration") &&
      !(z.at("duration").is_number() && z.at("duration").get<double>() == 0.0))
    s["duration"] = z.at("duration");
  if (type == "rest") {
    unused("peak_accel", 0.0, "a rest");
    unused("profile", "", "a rest");
  } else {
    if (z.contains("peak_accel") &&
        !(z.at("peak_accel").is_number() && z.at("peak_accel").get<double>() == 0.0))
      s["peak_accel"] = z.at("peak_accel");
    if (z.contains("profile")) s["profile"] = z.at("profile");
  }
  return s;
}

json unrosify(json t) {
  if (t.contains("robot") && t["robot"].is_object()) {
    json& r = t["robot"];
    if (r.contains("A")) {
      const json& a = r["A"];
      if (!a.is_object() || a.size() != 2 || !a.contains("x") || !a.contains("y"))
        throw ParamError("robot.A", "a map {x: [x0, x1], y: [y0, y1]}", show(a));
      for (const char* k : {"x", "y"})
        if (!a.at(k).is_array() || a.at(k).size() != 2)
          throw ParamError(std::string("robot.A.") + k, "an array of 2 numbers", show(a.at(k)));
      r["A"] =
          json::array({json::array({a["x"][0], a["y"][0]}), json::array({a["x"][1], a["y"][1]})});
    }
    if (r.contains("masses")) r["masses"] = zip(r["masses"], "robot.masses", kMassKeys);
  }
  if (t.contains("scenario") && t["scenario"].is_object() && t["scenario"].contains("segments")) {
    const json z = zip(t["scenario"]["segments"], "scenario.segments", kSegmentKeys);
    json segs = json::array();
    for (size_t i = 0; i < z.size(); ++i)
      segs.push_back(segmentFromParallel(z[i], i, "scenario.segments"));
    t["scenario"]["segments"] = segs;
  }
  return t;
}

// ---- emitter --------------------------------------------------------------------------------

bool plainKey(const std::string& k) {
  // '*' or '-' first would read as an alias or a sequence entry, "null" as no key.
  if (k.empty() || k[0] == '*' || k[0] == '-' || k == "null" || k == "Null" || k == "NULL")
    return false;
  for (char c : k)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '/' ||
          c == '*' || c == '-'))
      return false;
  return true;
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\r':
        o += "\\r";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          static const char* hex = "0123456789ABCDEF";
          o += "\\x";
          o += hex[c >> 4];
          o += hex[c & 15];
        } else {
          o += ch;
        }
    }
  }
  return o + "\"";
}

std::string scalar(const json& v) {
  if (v.is_string()) return quoted(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return v.dump();
  if (v.is_number_float()) return exactLiteral(v.get<double>());
  throw Error("yaml export: not a scalar: " + show(v));
}

std::string unitComment(const std::string& path) {
  if (path.rfind("export.units", 0) == 0) return {};
  std::string u = export_detail::unitOf(path);
  if (u.empty() && path.size() > 2) {
    const std::string tail = path.substr(path.size() - 2);
    if (tail == "_x" || tail == "_y" || tail == ".x" || tail == ".y")
      u = export_detail::unitOf(path.substr(0, path.size() - 2));
  }
  return u.empty() ? std::string{} : "  # " + u;
}

void emitMap(const json& obj, int indent, const std::string& path, std::ostringstream& out) {
  const std::string ind(static_cast<size_t>(indent), ' ');
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const std::string key = plainKey(it.key()) ? it.key() : quoted(it.key());
    const std::string p = path.empty() ? it.key() : path + "." + it.key();
    const json& v = it.value();
    if (v.is_object()) {
      if (v.empty()) throw Error("yaml export: empty map at " + p);
      out << ind << key << ":\n";
      emitMap(v, indent + 2, p, out);
    } else if (v.is_array()) {
      if (v.empty()) throw Error("yaml export: empty array at " + p);
      out << ind << key << ": [";
      for (size_t i = 0; i < v.size(); ++i) out << (i ? ", " : "") << scalar(v[i]);
      out << "]" << unitComment(p) << "\n";
    } else {
      out << ind << key << ": " << scalar(v) << unitComment(p) << "\n";
    }
  }
}

// ---- reader ---------------------------------------------------------------------------------

// The reader takes yaml-cpp's parse events (not its Node tree): the tree is built here, on an
// explicit stack, so that the nesting bound, duplicate keys, anchors and the line of every value
// are checked as the parser goes, and a scalar's style (plain or quoted) is still known.

/// Nesting bound (maps and sequences, the node and ros__parameters included). The export nests
/// 7 deep (export.design.K_A.a); yaml-cpp recurses per level, and the handler stops it here.
constexpr size_t kMaxDepth = 64;
/// Longest scalar (key or value): the longest the export writes is a mass's name.
constexpr size_t kMaxScalar = 4096;
/// A key is a parameter's name (the longest is under 40 bytes), and a parameter's path a few of
/// them: longer ones are refused before they are carried into a refusal's field name (a fuzzed
/// 2 000-byte key made an unbounded message).
constexpr size_t kMaxKey = 128;
constexpr size_t kMaxPath = 512;

/// Flow collections ([...] and {...}) are refused deeper than kMaxDepth before yaml-cpp sees
/// the text: its scanner tokenizes a whole flow collection before the first event reaches the
/// handler, so 8 million '[' (16 MiB, the reader's bound) took minutes and gigabytes there.
/// A lexical pass in constant memory that never under-counts: every '[' and '{' outside a
/// comment opens one level, a ']' or '}' closes one only outside quoted scalars. A quote is
/// taken as opening a quoted scalar wherever YAML allows one to start (after a blank, a line
/// start, '[', '{', ',', ':' or '-'), so no real quoted scalar is missed; a quote that only
/// looks like one (rock 'n roll) can only ignore closings, i.e. refuse a file that is not too
/// deep, never accept one that is (a hand-written set would need 64 brackets after it).
/// Returns the line and column (1-based) of the first bracket beyond the bound, or {0, 0}.
std::pair<int, int> flowTooDeep(const std::string& text) {
  size_t depth = 0;
  int line = 1, col = 0;
  char quote = 0;  // ' or " while inside a quoted scalar
  bool comment = false;
  char prev = '\n';
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    ++col;
    if (c == '\n') {
      ++line;
      col = 0;
      comment = false;
      prev = c;
      continue;
    }
    if (comment) continue;
    if (c == '[' || c == '{') {
      if (++depth > kMaxDepth) return {line, col};
    } else if (quote == '"') {
      if (c == '\\' && i + 1 < text.size() && text[i + 1] != '\n')
        ++i, ++col;  // an escape: the next character is not the closing quote
      else if (c == '"')
        quote = 0;
    } else if (quote == '\'') {
      if (c == '\'' && i + 1 < text.size() && text[i + 1] == '\'')
        ++i, ++col;  // '' inside a single-quoted scalar
      else if (c == '\'')
        quote = 0;
    } else {
      const bool start = prev == '\n' || prev == ' ' || prev == '\t' || prev == '[' ||
                         prev == '{' || prev == ',' || prev == ':' || prev == '-';
      if (c == '#' && (prev == '\n' || prev == ' ' || prev == '\t'))
        comment = true;
      else if ((c == '"' || c == '\'') && start)
        quote = c;
      else if ((c == ']' || c == '}') && depth > 0)
        --depth;
    }
    prev = c;
  }
  return {0, 0};
}

std::string lineField(int no) {
  return "yaml line " + std::to_string(no);
}

std::string lineOf(const YAML::Mark& m) {
  return "line " + std::to_string(m.line + 1);
}

/// A scalar's text for an error message, shortened as show() shortens json.
std::string shown(const std::string& s) {
  return show(json(s.size() > 80 ? s.substr(0, 80) : s));
}

/// YAML 1.2 core schema number: [-+]? digits, or a decimal float with '.' and/or an exponent.
bool isNumberText(const std::string& s, bool& isInt) {
  size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0, frac = 0;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  bool dot = false, exp = false;
  if (i < s.size() && s[i] == '.') {
    dot = true;
    ++i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++frac;
  }
  if (digits + frac == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    exp = true;
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t ed = 0;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++ed;
    if (ed == 0) return false;
  }
  isInt = !dot && !exp;
  return i == s.size();
}

/// A plain (unquoted) scalar typed as ROS 2 types it: integer, double, bool, else a string.
/// NaN and infinities are refused here, since no parameter may be non-finite and a string
/// would hide the cause.
json plainScalar(const std::string& s, const std::string& path, const YAML::Mark& m) {
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  bool isInt = false;
  if (isNumberText(s, isInt)) {
    const char* b = s.data() + (s[0] == '+' ? 1 : 0);
    const char* e = s.data() + s.size();
    if (isInt) {
      long long v = 0;
      const auto r = std::from_chars(b, e, v);
      if (r.ec != std::errc() || r.ptr != e)
        throw ParamError(path, "an integer within 64 bits", shown(s), lineOf(m));
      return v;
    }
    double v = 0;
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
      throw ParamError(path, "a finite number", shown(s), lineOf(m));
    return v;
  }
  std::string low;
  for (char c : s) low += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* nf : {".nan", "nan", ".inf", "+.inf", "-.inf", "inf", "+inf", "-inf"})
    if (low == nf) throw ParamError(path, "a finite number", s, lineOf(m));
  return s;
}

/// Builds the parameter tree from the parse events. Levels: 0 the file's map (one node),
/// 1 the node's map (ros__parameters alone), 2 and deeper the parameters; the paths of the
/// errors are the parameter set's own ("controller.Ts"), without the two outer levels.
class TreeBuilder final : public YAML::EventHandler {
 public:
  struct Frame {
    bool map = false;
    bool flow = false;
    std::string path;  ///< the parameter path of this map or sequence ("" above level 2)
    json value;
    bool hasKey = false;  ///< a map's key read, its value not yet
    std::string key;
    YAML::Mark keyMark;
    std::map<std::string, int> keyLines;  ///< for the duplicate's message
  };

  void OnDocumentStart(const YAML::Mark& m) override {
    if (++documents_ > 1)
      throw ParamError(lineField(m.line + 1), "one document (ROS 2 reads one per file)",
                       "a second document");
  }
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& m, YAML::anchor_t anchor) override {
    if (anchor != YAML::NullAnchor) refuseAnchor(m);
    if (stack_.empty()) return;  // an empty document: root_ stays null
    Frame& f = stack_.back();
    if (f.map && !f.hasKey)
      throw ParamError(lineField(m.line + 1), "a key", "an empty or null key");
    if (level() == 2) {  // "ros__parameters:" with nothing below: no parameters
      add(json::object());
      return;
    }
    const YAML::Mark at = f.map ? f.keyMark : m;  // a missing value's mark is the next line's
    checkStructure(at, "nothing");
    throw ParamError(slotPath(), "a value", "nothing (null)", lineOf(at));
  }

  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override {
    throw ParamError(lineField(m.line + 1), "no aliases (ROS 2 refuses them)", "an alias (*)");
  }

  void OnAnchor(const YAML::Mark& m, const std::string&) override { refuseAnchor(m); }

  void OnScalar(const YAML::Mark& m, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    // yaml-cpp tags an untagged plain scalar "?" and an untagged quoted or block one "!".
    if (tag != "?" && tag != "!") refuseTag(m, tag);
    if (anchor != YAML::NullAnchor) refuseAnchor(m);
    // A parameter file is UTF-8 text (JSON, the canonical form and the hash need it): a key or
    // value of other bytes is refused here, naming its place, not later as a failure.
    if (!isValidUtf8(value)) {
      const bool key = !stack_.empty() && stack_.back().map && !stack_.back().hasKey;
      throw ParamError(stack_.empty() || level() < 3 ? lineField(m.line + 1)
                       : key                         ? stack_.back().path + ".(a key)"
                                                     : slotPath(),
                       "valid UTF-8 text", "other bytes", lineOf(m));
    }
    if (!stack_.empty() && stack_.back().map && !stack_.back().hasKey) {
      readKey(m, value);
      return;
    }
    checkStructure(m, shown(value));
    if (value.size() > kMaxScalar)
      throw ParamError(slotPath(), "a value of at most " + std::to_string(kMaxScalar) + " bytes",
                       std::to_string(value.size()) + " bytes, starting " + shown(value),
                       lineOf(m));
    if (level() >= 3 && !stack_.back().map) lines_.emplace(slotPath(), m.line + 1);
    add(tag == "?" ? plainScalar(value, slotPath(), m) : json(value));
  }

  void OnSequenceStart(const YAML::Mark& m, const std::string& tag, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value style) override {
    if (anchor != YAML::NullAnchor) refuseAnchor(m);
    open(m, tag, false, style == YAML::EmitterStyle::Flow);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string& tag, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value style) override {
    if (anchor != YAML::NullAnchor) refuseAnchor(m);
    open(m, tag, true, style == YAML::EmitterStyle::Flow);
  }
  void OnMapEnd() override { close(); }

  const json& root() const { return root_; }
  /// The line of every parameter path read ("controller.Ts", "robot.masses.m[2]").
  const std::map<std::string, int>& lines() const { return lines_; }
  /// The parameter path of the innermost flow collection still open ("" if none): a syntax
  /// error inside "[...]" is an error of that parameter.
  std::string openFlowPath() const {
    for (auto it = stack_.rbegin(); it != stack_.rend(); ++it)
      if (it->flow) return it->path;
    return {};
  }

 private:
  /// Level of the next value: 0 the file, 1 a node's map, 2 ros__parameters' value, ...
  size_t level() const { return stack_.size(); }

  /// Path of the slot the next value fills: the pending key, or the sequence's next index.
  std::string slotPath() const {
    const Frame& f = stack_.back();
    if (!f.map) return f.path + "[" + std::to_string(f.value.size()) + "]";
    if (level() < 3) return lineField(f.keyMark.line + 1);
    return f.path.empty() ? f.key : f.path + "." + f.key;
  }

  [[noreturn]] static void refuseAnchor(const YAML::Mark& m) {
    throw ParamError(lineField(m.line + 1), "no anchors (their aliases are refused, as by ROS 2)",
                     "an anchor (&)");
  }

  [[noreturn]] void refuseTag(const YAML::Mark& m, const std::string& tag) const {
    throw ParamError(stack_.empty() || level() < 3 ? lineField(m.line + 1) : slotPath(),
                     "a value without a tag (ROS 2 types a parameter by its text)", shown(tag),
                     lineOf(m));
  }

  /// The two outer levels hold maps: a scalar or sequence there is a malformed file.
  void checkStructure(const YAML::Mark& m, const std::string& got) const {
    if (level() == 0)
      throw ParamError(lineField(m.line + 1), "a node holding ros__parameters", got);
    if (level() == 1)
      throw ParamError(lineField(m.line + 1), "\"ros__parameters:\" indented below the node", got);
    if (level() == 2)
      throw ParamError(lineField(m.line + 1), "the parameters, a map below ros__parameters", got);
  }

  void readKey(const YAML::Mark& m, const std::string& key) {
    Frame& f = stack_.back();
    const std::string path = f.path.empty() ? key : f.path + "." + key;
    if (key.size() > kMaxKey)
      throw ParamError(level() < 3 ? lineField(m.line + 1) : shortText(f.path) + ".(a key)",
                       "a key of at most " + std::to_string(kMaxKey) + " bytes",
                       std::to_string(key.size()) + " bytes, starting " + shown(key), lineOf(m));
    if (path.size() > kMaxPath)
      throw ParamError(shortText(path),
                       "a parameter path of at most " + std::to_string(kMaxPath) + " bytes",
                       std::to_string(path.size()) + " bytes", lineOf(m));
    if (level() == 1 && !f.value.empty())
      throw ParamError(lineField(m.line + 1),
                       "nothing after the node's ros__parameters (one node per file)",
                       shown(key) + ":");
    if (level() == 2 && (key != "ros__parameters" || !f.value.empty()))
      throw ParamError(lineField(m.line + 1), "\"ros__parameters:\" alone in the node",
                       shown(key) + ":");
    if (const auto first = f.keyLines.find(key); first != f.keyLines.end())
      throw ParamError(level() < 3 ? lineField(m.line + 1) : path, "one entry per key",
                       "a second " + shown(key),
                       lineOf(m) + ", the first on line " + std::to_string(first->second));
    f.keyLines.emplace(key, m.line + 1);
    if (level() >= 3) lines_.emplace(path, m.line + 1);
    f.hasKey = true;
    f.key = key;
    f.keyMark = m;
  }

  void open(const YAML::Mark& m, const std::string& tag, bool map, bool flow) {
    if (tag != "?" && tag != "!" && !tag.empty()) refuseTag(m, tag);
    if (stack_.size() >= kMaxDepth)  // checked before yaml-cpp recurses one level deeper
      throw ParamError(lineField(m.line + 1),
                       "a nesting of at most " + std::to_string(kMaxDepth) + " maps and sequences",
                       "a deeper one");
    Frame f;
    f.map = map;
    f.flow = flow;
    if (!stack_.empty()) {
      const Frame& top = stack_.back();
      if (top.map && !top.hasKey)
        throw ParamError(lineField(m.line + 1), "a scalar key", map ? "a map" : "a sequence");
      if (!top.map)
        throw ParamError(slotPath(), "a scalar (a ROS 2 array holds scalars)",
                         map ? "a map" : "a sequence", lineOf(m));
      if (level() >= 3) f.path = slotPath();
    }
    if (!map && level() <= 2) checkStructure(m, "a sequence");
    f.value = map ? json::object() : json::array();
    stack_.push_back(std::move(f));
  }

  void close() {
    json v = std::move(stack_.back().value);
    stack_.pop_back();
    add(std::move(v));
  }

  void add(json v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return;
    }
    Frame& f = stack_.back();
    if (f.map) {
      f.value[f.key] = std::move(v);
      f.hasKey = false;
    } else {
      f.value.push_back(std::move(v));
    }
  }

  std::vector<Frame> stack_;
  std::map<std::string, int> lines_;
  json root_;
  int documents_ = 0;
};

}  // namespace

std::string yamlFromTree(const json& tree, const std::string& header_comment) {
  std::ostringstream out;
  std::istringstream h(header_comment);
  for (std::string line; std::getline(h, line);)
    out << "#" << (line.empty() ? "" : " ") << line << "\n";
  out << kNode << ":\n  ros__parameters:\n";
  emitMap(rosify(tree), 4, "", out);
  return out.str();
}

json treeFromYaml(const std::string& text, std::map<std::string, int>* lines) {
  if (text.size() > kMaxYamlBytes)
    throw ParamError("yaml", "at most " + byteBoundText(kMaxYamlBytes) + " of YAML",
                     std::to_string(text.size()) + " bytes");
  if (const auto [l, c] = flowTooDeep(text); l > 0)
    throw ParamError("yaml line " + std::to_string(l) + ", column " + std::to_string(c),
                     "a nesting of at most " + std::to_string(kMaxDepth) + " maps and sequences",
                     "a deeper one");
  std::istringstream in(text);
  TreeBuilder b;
  try {
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(b)) {
    }
  } catch (const YAML::Exception& e) {
    // yaml-cpp's messages are fixed texts ("end of sequence flow not found"), never the input.
    const std::string at =
        "line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1);
    const std::string flow = b.openFlowPath();
    if (!flow.empty()) throw ParamError(flow, "valid YAML", e.msg, at);
    throw ParamError("yaml " + at, "valid YAML", e.msg);
  }
  const json& root = b.root();
  if (root.is_null() || root.empty())
    throw ParamError("yaml", "a node holding ros__parameters", "an empty file");
  const json& node = root.begin().value();
  if (!node.contains("ros__parameters"))
    throw ParamError("yaml line 1", "\"ros__parameters:\" indented below the node", "nothing");
  if (lines) *lines = b.lines();
  return unrosify(node.at("ros__parameters"));
}

}  // namespace fivebar
