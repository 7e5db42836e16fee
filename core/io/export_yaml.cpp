// The ROS 2 parameter file (yaml export) and its reader.
//
// Why hand-written: the project's dependency set (cmake/Dependencies.cmake) has no YAML
// library, and the file is a small, fixed shape. The emitter writes, and the reader reads,
// exactly this subset of YAML 1.2 (block style):
//   - comments: '#' to the end of the line (outside a quoted string), blank lines;
//   - nesting: "key:" alone opens a map whose entries are indented further (spaces only, the
//     same indentation for every entry of one map);
//   - "key: scalar" and "key: [scalar, scalar, ...]" (a one-line flow sequence of scalars);
//   - keys: plain [A-Za-z0-9_./*-]+ or a double-quoted string;
//   - scalars: double-quoted strings (escapes \" \\ \/ \n \r \t \b \f \0 \xNN \uNNNN), true,
//     false, integers, and decimal floating-point numbers (no .nan/.inf: a parameter must be
//     finite). Unquoted strings, flow maps, anchors, multi-line scalars and several documents
//     are not part of the subset and are rejected with the line.
// Numbers: integers stay integers; doubles are written as the shortest text that reads back
// exactly, always with a '.' (ROS 2 types a parameter by its text: "25" is an integer, "25.0"
// a double), so the file round-trips the parameter set bit for bit.
// ROS 2 parameters are scalars, arrays of one scalar type, or nested maps: the studio's nested
// arrays are flattened into parallel arrays (robot.A -> A.x/A.y, robot.masses -> masses.name,
// .body, .leg, .s, .m; scenario.segments -> segments.type, .to_x, ..., with 0.0 / "" where a
// field does not apply to a segment's type) and rebuilt on import.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "core/common/error.hpp"
#include "core/io/export.hpp"
#include "core/io/export_detail.hpp"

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
      throw ParamError(path + "." + it.key(), "a known field (" + known + ")",
                       "unknown field \"" + it.key() + "\"");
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
  if (k.empty()) return false;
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

struct Line {
  int no = 0;
  int indent = 0;
  std::string text;  ///< after the indentation, comment removed, right-trimmed
};

std::string lineField(int no) {
  return "yaml line " + std::to_string(no);
}

/// Index just past the closing quote of the double-quoted string starting at s[i] == '"'.
size_t quotedEnd(const std::string& s, size_t i, int no) {
  for (size_t j = i + 1; j < s.size(); ++j) {
    if (s[j] == '\\')
      ++j;
    else if (s[j] == '"')
      return j + 1;
  }
  throw ParamError(lineField(no), "a closing '\"'", s.substr(i));
}

void appendUtf8(std::string& o, uint32_t cp) {
  if (cp < 0x80) {
    o += static_cast<char>(cp);
  } else if (cp < 0x800) {
    o += static_cast<char>(0xC0 | (cp >> 6));
    o += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    o += static_cast<char>(0xE0 | (cp >> 12));
    o += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    o += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    o += static_cast<char>(0xF0 | (cp >> 18));
    o += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    o += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    o += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

/// The value of the double-quoted string s (quotes included).
std::string unquote(const std::string& s, int no) {
  std::string o;
  for (size_t i = 1; i + 1 < s.size(); ++i) {
    if (s[i] != '\\') {
      o += s[i];
      continue;
    }
    const char e = s[++i];
    const auto hexDigits = [&](size_t n) {
      if (i + n >= s.size())
        throw ParamError(lineField(no), std::to_string(n) + " hex digits after \\", s);
      uint32_t v = 0;
      const auto r = std::from_chars(s.data() + i + 1, s.data() + i + 1 + n, v, 16);
      if (r.ptr != s.data() + i + 1 + n)
        throw ParamError(lineField(no), std::to_string(n) + " hex digits after \\", s);
      i += n;
      return v;
    };
    switch (e) {
      case '"':
        o += '"';
        break;
      case '\\':
        o += '\\';
        break;
      case '/':
        o += '/';
        break;
      case 'n':
        o += '\n';
        break;
      case 'r':
        o += '\r';
        break;
      case 't':
        o += '\t';
        break;
      case 'b':
        o += '\b';
        break;
      case 'f':
        o += '\f';
        break;
      case '0':
        o += '\0';
        break;
      case 'x':
        appendUtf8(o, hexDigits(2));
        break;
      case 'u': {
        const uint32_t cp = hexDigits(4);
        if (cp >= 0xD800 && cp <= 0xDFFF)
          throw ParamError(lineField(no), "a code point outside the surrogates", s);
        appendUtf8(o, cp);
        break;
      }
      default:
        throw ParamError(lineField(no),
                         "a known escape (\\\" \\\\ \\/ \\n \\r \\t \\b \\f \\0 \\x \\u)", s);
    }
  }
  return o;
}

std::vector<Line> splitLines(const std::string& text) {
  std::vector<Line> lines;
  std::istringstream in(text);
  std::string raw;
  int no = 0;
  while (std::getline(in, raw)) {
    ++no;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    size_t ind = 0;
    while (ind < raw.size() && raw[ind] == ' ') ++ind;
    if (ind < raw.size() && raw[ind] == '\t')
      throw ParamError(lineField(no), "indentation by spaces", "a tab");
    std::string t = raw.substr(ind);
    for (size_t i = 0; i < t.size(); ++i) {  // strip the comment, outside quotes
      if (t[i] == '"')
        i = quotedEnd(t, i, no) - 1;
      else if (t[i] == '#' && (i == 0 || t[i - 1] == ' ' || t[i - 1] == '\t')) {
        t.resize(i);
        break;
      }
    }
    while (!t.empty() && (t.back() == ' ' || t.back() == '\t')) t.pop_back();
    if (t.empty()) continue;
    if (t == "---" || t == "...")
      throw ParamError(lineField(no), "one document without markers", t);
    lines.push_back({no, static_cast<int>(ind), t});
  }
  return lines;
}

bool isFloatText(const std::string& s, bool& isInt) {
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

json plainScalar(const std::string& s, const std::string& path, int no) {
  if (s == "true") return true;
  if (s == "false") return false;
  bool isInt = false;
  if (isFloatText(s, isInt)) {
    const char* b = s.data() + (s[0] == '+' ? 1 : 0);
    const char* e = s.data() + s.size();
    if (isInt) {
      long long v = 0;
      const auto r = std::from_chars(b, e, v);
      if (r.ec != std::errc() || r.ptr != e)
        throw ParamError(path, "an integer within 64 bits", s, "line " + std::to_string(no));
      return v;
    }
    double v = 0;
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
      throw ParamError(path, "a finite number", s, "line " + std::to_string(no));
    return v;
  }
  std::string low;
  for (char c : s) low += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* nf : {".nan", "nan", ".inf", "+.inf", "-.inf", "inf", "+inf", "-inf"})
    if (low == nf) throw ParamError(path, "a finite number", s, "line " + std::to_string(no));
  throw ParamError(
      path, "a number, true, false or a double-quoted string (the YAML subset of the export)", s,
      "line " + std::to_string(no));
}

json value(const std::string& rest, const std::string& path, int no) {
  if (rest[0] == '"') {
    const size_t end = quotedEnd(rest, 0, no);
    if (end != rest.size())
      throw ParamError(path, "one quoted string", rest, "line " + std::to_string(no));
    return unquote(rest, no);
  }
  if (rest[0] == '{' || rest[0] == '&' || rest[0] == '*' || rest[0] == '|' || rest[0] == '>' ||
      rest[0] == '!')
    throw ParamError(path, "a scalar or a one-line [sequence] (the YAML subset of the export)",
                     rest, "line " + std::to_string(no));
  if (rest[0] != '[') return plainScalar(rest, path, no);
  json a = json::array();
  size_t i = 1;
  const auto skip = [&] {
    while (i < rest.size() && rest[i] == ' ') ++i;
  };
  skip();
  if (i < rest.size() && rest[i] == ']') {
    if (i + 1 != rest.size())
      throw ParamError(path, "nothing after ']'", rest, "line " + std::to_string(no));
    return a;
  }
  for (;;) {
    skip();
    if (i >= rest.size())
      throw ParamError(path, "a closing ']' on the same line", rest, "line " + std::to_string(no));
    const std::string ip = path + "[" + std::to_string(a.size()) + "]";
    if (rest[i] == '"') {
      const size_t end = quotedEnd(rest, i, no);
      a.push_back(unquote(rest.substr(i, end - i), no));
      i = end;
    } else {
      if (rest[i] == '[' || rest[i] == '{')
        throw ParamError(ip, "a scalar (nested sequences are flattened in the export)", rest,
                         "line " + std::to_string(no));
      size_t j = i;
      while (j < rest.size() && rest[j] != ',' && rest[j] != ']') ++j;
      std::string tok = rest.substr(i, j - i);
      while (!tok.empty() && tok.back() == ' ') tok.pop_back();
      if (tok.empty()) throw ParamError(ip, "a value", "nothing", "line " + std::to_string(no));
      a.push_back(plainScalar(tok, ip, no));
      i = j;
    }
    skip();
    if (i < rest.size() && rest[i] == ',') {
      ++i;
      continue;
    }
    if (i < rest.size() && rest[i] == ']') {
      if (i + 1 != rest.size())
        throw ParamError(path, "nothing after ']'", rest, "line " + std::to_string(no));
      return a;
    }
    throw ParamError(path, "',' or ']'", rest.substr(i), "line " + std::to_string(no));
  }
}

/// "key: rest" -> key, rest (rest empty for "key:").
void splitKey(const Line& l, std::string& key, std::string& rest) {
  const std::string& t = l.text;
  size_t colon;
  if (t[0] == '"') {
    const size_t end = quotedEnd(t, 0, l.no);
    key = unquote(t.substr(0, end), l.no);
    colon = end;
    if (colon >= t.size() || t[colon] != ':')
      throw ParamError(lineField(l.no), "':' after the key", t);
  } else {
    colon = t.find(':');
    while (colon != std::string::npos && colon + 1 < t.size() && t[colon + 1] != ' ')
      colon = t.find(':', colon + 1);
    if (colon == std::string::npos)
      throw ParamError(lineField(l.no), "a \"key: value\" or \"key:\" line", t);
    key = t.substr(0, colon);
    if (!plainKey(key))
      throw ParamError(lineField(l.no), "a key of [A-Za-z0-9_./*-] or a double-quoted key", key);
  }
  rest = t.substr(colon + 1);
  const size_t b = rest.find_first_not_of(' ');
  rest = b == std::string::npos ? std::string{} : rest.substr(b);
}

json block(const std::vector<Line>& lines, size_t& i, int indent, const std::string& path) {
  json obj = json::object();
  while (i < lines.size() && lines[i].indent >= indent) {
    const Line& l = lines[i];
    if (l.indent > indent)
      throw ParamError(
          lineField(l.no),
          "an indentation of " + std::to_string(indent) + " spaces (as the map's first entry)",
          std::to_string(l.indent) + " spaces");
    std::string key, rest;
    splitKey(l, key, rest);
    const std::string p = path.empty() ? key : path + "." + key;
    if (obj.contains(key))
      throw ParamError(p, "one entry per key", "a second \"" + key + "\"",
                       "line " + std::to_string(l.no));
    ++i;
    if (rest.empty()) {
      if (i >= lines.size() || lines[i].indent <= indent)
        throw ParamError(p, "a value or an indented map", "nothing",
                         "line " + std::to_string(l.no));
      obj[key] = block(lines, i, lines[i].indent, p);
    } else {
      obj[key] = value(rest, p, l.no);
    }
  }
  return obj;
}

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

json treeFromYaml(const std::string& text) {
  const std::vector<Line> lines = splitLines(text);
  if (lines.empty()) throw ParamError("yaml", "a node holding ros__parameters", "an empty file");
  // The node's name is free (fivebar_controller, /**, ...); the paths of the errors below are
  // the parameter set's own ("controller.Ts"), without the two outer levels.
  std::string node, rest;
  if (lines[0].indent != 0)
    throw ParamError(lineField(lines[0].no), "no indentation on the node's line",
                     std::to_string(lines[0].indent) + " spaces");
  splitKey(lines[0], node, rest);
  if (!rest.empty())
    throw ParamError(lineField(lines[0].no), "a node line such as \"" + std::string(kNode) + ":\"",
                     lines[0].text);
  std::string rp;
  if (lines.size() < 2 || lines[1].indent == 0)
    throw ParamError(node, "ros__parameters: indented below the node",
                     lines.size() < 2 ? "nothing" : lines[1].text);
  splitKey(lines[1], rp, rest);
  if (rp != "ros__parameters" || !rest.empty())
    throw ParamError(lineField(lines[1].no), "\"ros__parameters:\"", lines[1].text);
  size_t i = 2;
  json params = json::object();
  if (i < lines.size() && lines[i].indent > lines[1].indent)
    params = block(lines, i, lines[i].indent, "");
  if (i < lines.size())
    throw ParamError(lineField(lines[i].no),
                     "nothing after the node's ros__parameters (one node per file)", lines[i].text);
  return unrosify(params);
}

}  // namespace fivebar
