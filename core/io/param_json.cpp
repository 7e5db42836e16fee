#include "core/io/param_json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "core/common/error.hpp"
#include "core/link/sha256.hpp"

namespace fivebar {
namespace {

using nlohmann::json;

std::string show(const json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

/// Strict reader of one JSON object: typed getters that name the field, and a final check that
/// no unknown key is left.
class Obj {
 public:
  Obj(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) throw ParamError(path_.empty() ? "(top level)" : path_, "an object", show(j_));
  }
  ~Obj() = default;
  std::string field(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) {
    seen_.insert(k);
    return j_.contains(k);
  }
  const json& at(const std::string& k) { seen_.insert(k); return j_.at(k); }

  void num(const std::string& k, double& out) {
    if (!has(k)) return;
    const json& v = j_.at(k);
    if (!v.is_number()) throw ParamError(field(k), "a number", show(v));
    out = v.get<double>();
    if (!std::isfinite(out)) throw ParamError(field(k), "a finite number", show(v));
  }
  void integer(const std::string& k, int& out) {
    if (!has(k)) return;
    const json& v = j_.at(k);
    if (!v.is_number_integer()) throw ParamError(field(k), "an integer", show(v));
    out = toInt(v, field(k));
  }
  void boolean(const std::string& k, bool& out) {
    if (!has(k)) return;
    const json& v = j_.at(k);
    if (!v.is_boolean()) throw ParamError(field(k), "true or false", show(v));
    out = v.get<bool>();
  }
  void str(const std::string& k, std::string& out) {
    if (!has(k)) return;
    const json& v = j_.at(k);
    if (!v.is_string()) throw ParamError(field(k), "a string", show(v));
    out = v.get<std::string>();
  }
  void vec2(const std::string& k, Vec2& out) {
    if (!has(k)) return;
    out = readVec2(j_.at(k), field(k));
  }
  void pair(const std::string& k, std::array<double, 2>& out) {
    if (!has(k)) return;
    const Vec2 v = readVec2(j_.at(k), field(k));
    out = {v.x(), v.y()};
  }
  void intPair(const std::string& k, std::array<int, 2>& out) {
    if (!has(k)) return;
    const json& v = j_.at(k);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer())
      throw ParamError(field(k), "an array of 2 integers", show(v));
    out = {toInt(v[0], field(k) + "[0]"), toInt(v[1], field(k) + "[1]")};
  }
  /// An integer that fits an int (get<int>() would wrap 4294967297 to 1 silently).
  static int toInt(const json& v, const std::string& f) {
    const bool fits = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                          : v.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                                v.get<std::int64_t>() <= std::numeric_limits<int>::max();
    if (!fits) throw ParamError(f, "an integer of 32 bits", show(v));
    return static_cast<int>(v.get<std::int64_t>());
  }
  static Vec2 readVec2(const json& v, const std::string& f) {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      throw ParamError(f, "an array of 2 numbers", show(v));
    const Vec2 r(v[0].get<double>(), v[1].get<double>());
    if (!std::isfinite(r.sum())) throw ParamError(f, "finite numbers", show(v));
    return r;
  }
  /// Throws on the first key that no getter asked for.
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!seen_.count(it.key())) {
        std::string known;
        for (const auto& s : seen_) known += (known.empty() ? "" : ", ") + s;
        throw ParamError(field(it.key()), "a known field (" + known + ")",
                         "unknown field \"" + it.key() + "\"");
      }
  }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> seen_;
};

const char* bodyName(Body b) {
  switch (b) {
    case Body::Crank: return "crank";
    case Body::Rod: return "rod";
    case Body::EndEffector: break;
  }
  return "end_effector";
}

json segmentToJson(const SegmentSpec& s) {
  json j{{"type", s.type}};
  if (s.type == "line") j["to"] = {s.to.x(), s.to.y()};
  if (s.type == "arc") {
    j["center"] = {s.center.x(), s.center.y()};
    j["angle"] = s.angle;
  }
  if (s.duration > 0) j["duration"] = s.duration;
  if (s.type != "rest") {
    if (s.peak_accel > 0) j["peak_accel"] = s.peak_accel;
    j["profile"] = s.profile;
  }
  return j;
}

SegmentSpec segmentFromJson(const json& j, const std::string& path) {
  Obj o(j, path);
  SegmentSpec s;
  o.str("type", s.type);
  if (s.type != "line" && s.type != "arc" && s.type != "rest")
    throw ParamError(o.field("type"), "line, arc or rest", "\"" + s.type + "\"");
  if (s.type == "line") {
    if (!o.has("to")) throw ParamError(o.field("to"), "the end point [x, y] of the line", "nothing");
    o.vec2("to", s.to);
  }
  if (s.type == "arc") {
    o.vec2("center", s.center);
    o.num("angle", s.angle);
  }
  o.num("duration", s.duration);
  o.num("peak_accel", s.peak_accel);
  o.str("profile", s.profile);
  o.finish();
  return s;
}

void scenarioBody(Obj& o, ScenarioParams& s) {
  o.vec2("start", s.start);
  if (o.has("segments")) {
    const json& a = o.at("segments");
    if (!a.is_array()) throw ParamError(o.field("segments"), "an array of segments", show(a));
    s.segments.clear();
    for (size_t i = 0; i < a.size(); ++i)
      s.segments.push_back(segmentFromJson(a[i], o.field("segments") + "[" + std::to_string(i) + "]"));
  }
  o.num("speed_factor", s.speed_factor);
}

std::string lineCol(const std::string& text, size_t byte) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') { ++line; col = 1; } else ++col;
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
      if (f.array) p += "[" + std::to_string(f.count) + "]";
      else p += (p.empty() ? "" : ".") + f.key;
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

json parseText(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    std::string msg = e.what();
    const auto p = msg.find("]: ");
    throw ParamError(source, "valid JSON", "a syntax error at " + lineCol(text, e.byte > 0 ? e.byte - 1 : 0),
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

}  // namespace

json toJson(const ParamSet& p) {
  json masses = json::array();
  for (const PointMass& m : p.robot.masses)
    masses.push_back({{"name", m.name}, {"body", bodyName(m.body)}, {"leg", m.leg}, {"s", m.s}, {"m", m.m}});
  const auto v2 = [](const Vec2& v) { return json::array({v.x(), v.y()}); };
  const auto a2 = [](const std::array<double, 2>& v) { return json::array({v[0], v[1]}); };
  json scen{{"builtin", p.scenario.builtin}, {"speed_factor", p.scenario.speed_factor}};
  if (!p.scenario.file.empty()) scen["file"] = p.scenario.file;
  if (p.scenario.builtin == "custom") {
    scen["start"] = v2(p.scenario.start);
    json segs = json::array();
    for (const auto& s : p.scenario.segments) segs.push_back(segmentToJson(s));
    scen["segments"] = segs;
  }
  const MismatchParams& mm = p.plant.mismatch;
  return json{
      {"format", "fivebar-params"},
      {"version", p.version},
      {"robot",
       {{"A", json::array({v2(p.robot.A[0]), v2(p.robot.A[1])})},
        {"crank", a2(p.robot.crank)},
        {"rod", a2(p.robot.rod)},
        {"working_mode", {p.robot.working_mode[0], p.robot.working_mode[1]}},
        {"assembly_mode", p.robot.assembly_mode},
        {"masses", masses},
        {"I_m", p.robot.I_m},
        {"tau_max", a2(p.robot.tau_max)},
        {"gravity", v2(p.robot.gravity)},
        {"min_leg_sin", p.robot.min_leg_sin},
        {"min_rod_sin", p.robot.min_rod_sin}}},
      {"controller",
       {{"D", p.controller.D},
        {"T_el", p.controller.T_el},
        {"Ts", p.controller.Ts},
        {"discretization", p.controller.discretization},
        {"velocity_feedforward", p.controller.velocity_feedforward},
        {"acceleration_feedforward", p.controller.acceleration_feedforward}}},
      {"anti_windup",
       {{"mode", p.anti_windup.mode},
        {"T1", p.anti_windup.T1},
        {"T2", p.anti_windup.T2},
        {"gamma_rest", p.anti_windup.gamma_rest},
        {"k_select", p.anti_windup.k_select},
        {"gamma_max", p.anti_windup.gamma_max},
        {"T_t", p.anti_windup.T_t}}},
      {"saturation", {{"u_max", a2(p.saturation.u_max)}, {"mode", p.saturation.mode}}},
      {"scenario", scen},
      {"plant",
       {{"type", p.plant.type},
        {"T_el", p.plant.T_el},
        {"substeps", p.plant.substeps},
        {"mismatch",
         {{"payload", mm.payload},
          {"crank_mass_scale", mm.crank_mass_scale},
          {"rod_mass_scale", mm.rod_mass_scale},
          {"rotor_inertia_scale", mm.rotor_inertia_scale},
          {"viscous_active", mm.viscous_active},
          {"coulomb_active", mm.coulomb_active},
          {"viscous_passive", mm.viscous_passive},
          {"coulomb_passive", mm.coulomb_passive}}}}},
      {"simulation",
       {{"diverge_error", p.simulation.diverge_error},
        {"settle_tolerance", p.simulation.settle_tolerance},
        {"t_end", p.simulation.t_end}}},
  };
}

ParamSet paramsFromJson(const json& j) {
  ParamSet p;
  Obj top(j, "");
  if (top.has("format")) {
    std::string f;
    top.str("format", f);
    if (f != "fivebar-params") throw ParamError("format", "\"fivebar-params\"", "\"" + f + "\"");
  }
  top.integer("version", p.version);
  if (p.version != kParamFormatVersion)
    throw ParamError("version", std::to_string(kParamFormatVersion), std::to_string(p.version),
                     "this build reads format version " + std::to_string(kParamFormatVersion));
  if (top.has("robot")) {
    Obj o(top.at("robot"), "robot");
    if (o.has("A")) {
      const json& a = o.at("A");
      if (!a.is_array() || a.size() != 2) throw ParamError("robot.A", "two points [[x, y], [x, y]]", show(a));
      p.robot.A = {Obj::readVec2(a[0], "robot.A[0]"), Obj::readVec2(a[1], "robot.A[1]")};
    }
    o.pair("crank", p.robot.crank);
    o.pair("rod", p.robot.rod);
    o.intPair("working_mode", p.robot.working_mode);
    o.integer("assembly_mode", p.robot.assembly_mode);
    if (o.has("masses")) {
      const json& a = o.at("masses");
      if (!a.is_array()) throw ParamError("robot.masses", "an array of point masses", show(a));
      p.robot.masses.clear();
      for (size_t i = 0; i < a.size(); ++i) {
        Obj m(a[i], "robot.masses[" + std::to_string(i) + "]");
        PointMass pm;
        std::string body = "end_effector";
        m.str("name", pm.name);
        m.str("body", body);
        if (body == "crank") pm.body = Body::Crank;
        else if (body == "rod") pm.body = Body::Rod;
        else if (body == "end_effector") pm.body = Body::EndEffector;
        else throw ParamError(m.field("body"), "crank, rod or end_effector", "\"" + body + "\"");
        m.integer("leg", pm.leg);
        m.num("s", pm.s);
        m.num("m", pm.m);
        m.finish();
        p.robot.masses.push_back(pm);
      }
    }
    o.num("I_m", p.robot.I_m);
    o.pair("tau_max", p.robot.tau_max);
    o.vec2("gravity", p.robot.gravity);
    o.num("min_leg_sin", p.robot.min_leg_sin);
    o.num("min_rod_sin", p.robot.min_rod_sin);
    o.finish();
  }
  if (top.has("controller")) {
    Obj o(top.at("controller"), "controller");
    o.num("D", p.controller.D);
    o.num("T_el", p.controller.T_el);
    o.num("Ts", p.controller.Ts);
    o.str("discretization", p.controller.discretization);
    o.boolean("velocity_feedforward", p.controller.velocity_feedforward);
    o.boolean("acceleration_feedforward", p.controller.acceleration_feedforward);
    o.finish();
  }
  if (top.has("anti_windup")) {
    Obj o(top.at("anti_windup"), "anti_windup");
    o.str("mode", p.anti_windup.mode);
    o.num("T1", p.anti_windup.T1);
    o.num("T2", p.anti_windup.T2);
    o.str("gamma_rest", p.anti_windup.gamma_rest);
    o.str("k_select", p.anti_windup.k_select);
    o.num("gamma_max", p.anti_windup.gamma_max);
    o.num("T_t", p.anti_windup.T_t);
    o.finish();
  }
  if (top.has("saturation")) {
    Obj o(top.at("saturation"), "saturation");
    o.pair("u_max", p.saturation.u_max);
    o.str("mode", p.saturation.mode);
    o.finish();
  }
  if (top.has("scenario")) {
    Obj o(top.at("scenario"), "scenario");
    o.str("builtin", p.scenario.builtin);
    o.str("file", p.scenario.file);
    scenarioBody(o, p.scenario);
    o.finish();
  }
  if (top.has("plant")) {
    Obj o(top.at("plant"), "plant");
    o.str("type", p.plant.type);
    o.num("T_el", p.plant.T_el);
    o.integer("substeps", p.plant.substeps);
    if (o.has("mismatch")) {
      Obj m(o.at("mismatch"), "plant.mismatch");
      MismatchParams& mm = p.plant.mismatch;
      m.num("payload", mm.payload);
      m.num("crank_mass_scale", mm.crank_mass_scale);
      m.num("rod_mass_scale", mm.rod_mass_scale);
      m.num("rotor_inertia_scale", mm.rotor_inertia_scale);
      m.num("viscous_active", mm.viscous_active);
      m.num("coulomb_active", mm.coulomb_active);
      m.num("viscous_passive", mm.viscous_passive);
      m.num("coulomb_passive", mm.coulomb_passive);
      m.finish();
    }
    o.finish();
  }
  if (top.has("simulation")) {
    Obj o(top.at("simulation"), "simulation");
    o.num("diverge_error", p.simulation.diverge_error);
    o.num("settle_tolerance", p.simulation.settle_tolerance);
    o.num("t_end", p.simulation.t_end);
    o.finish();
  }
  top.finish();
  validate(p);
  return p;
}

ParamSet paramsFromText(const std::string& text, const std::string& source) {
  return paramsFromJson(parseText(text, source));
}

std::string readTextFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ParamError(path, "a readable file", "cannot open it");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

ParamSet readParamsFile(const std::string& path) { return paramsFromText(readTextFile(path), path); }

void writeFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw Error("cannot write " + tmp);
  size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd, text.data() + off, text.size() - off);
    if (n <= 0) {
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error("write failed: " + tmp);
    }
    off += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw Error("cannot flush " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    throw Error("cannot rename " + tmp + " to " + path);
  }
}

void writeParamsFile(const std::string& path, const ParamSet& p) {
  validate(p);
  writeFileAtomic(path, toJson(p).dump(2) + "\n");
}

std::string canonicalText(const ParamSet& p) { return toJson(p).dump(); }
std::string paramsHash(const ParamSet& p) { return link::sha256Hex(canonicalText(p)); }

ScenarioParams readScenarioFile(const std::string& path) {
  const std::string text = readTextFile(path);
  const json j = parseText(text, path);
  Obj o(j, "");
  ScenarioParams s;
  s.builtin = "custom";
  if (o.has("format")) {
    std::string f;
    o.str("format", f);
    if (f != "fivebar-scenario") throw ParamError(path + ": format", "\"fivebar-scenario\"", "\"" + f + "\"");
  }
  int version = 1;
  o.integer("version", version);
  if (version != 1) throw ParamError(path + ": version", "1", std::to_string(version));
  std::string name;
  o.str("name", name);
  std::string description;
  o.str("description", description);
  try {
    scenarioBody(o, s);
    o.finish();
  } catch (const ParamError& e) {
    throw ParamError(path + ": " + e.field(), e.bound(), e.value());
  }
  if (s.segments.empty()) throw ParamError(path + ": segments", "at least one segment", "none");
  return s;
}

json scenarioToJson(const ScenarioParams& s) {
  json segs = json::array();
  for (const auto& g : s.segments) segs.push_back(segmentToJson(g));
  return {{"format", "fivebar-scenario"}, {"version", 1}, {"start", {s.start.x(), s.start.y()}},
          {"segments", segs}, {"speed_factor", s.speed_factor}};
}

}  // namespace fivebar
