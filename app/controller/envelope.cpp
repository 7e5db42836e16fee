#include "app/controller/envelope.hpp"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/control/trajectory.hpp"
#include "core/io/param_files.hpp"
#include "core/io/read_file.hpp"
#include "core/link/json_text.hpp"
#include "core/model/fivebar.hpp"
#include "core/params/param_json.hpp"
#include "core/params/param_validate.hpp"
#include "core/params/schema.hpp"

namespace fivebar::controller {

namespace {

using nlohmann::json;
constexpr std::size_t kTextMax = link::kMaxViolationTextBytes;

/// At most n bytes, never ending inside a UTF-8 sequence.
std::string clipUtf8(std::string s, std::size_t n) {
  if (s.size() <= n) return s;
  s.resize(n);
  std::size_t i = s.size();
  while (i > 0 && (static_cast<unsigned char>(s[i - 1]) & 0xC0) == 0x80) --i;  // continuation
  if (i > 0 && static_cast<unsigned char>(s[i - 1]) >= 0xC0) {
    const unsigned char lead = static_cast<unsigned char>(s[i - 1]);
    const std::size_t len = lead >= 0xF0 ? 4 : lead >= 0xE0 ? 3 : 2;
    if (s.size() - (i - 1) < len) s.resize(i - 1);  // an incomplete last sequence
  }
  return s;
}

/// Valid UTF-8 (each malformed sequence as U+FFFD), at most n bytes.
std::string validText(std::string_view s, std::size_t n) {
  const std::string head(s.substr(0, std::min(s.size(), n)));
  const std::string quoted = json(head).dump(-1, ' ', false, json::error_handler_t::replace);
  return clipUtf8(json::parse(quoted).get<std::string>(), n);
}

std::string num(double v) {
  return numberText(v);
}

std::string boundText(const FieldBound& b) {
  if (b.min && b.max) return "[" + num(*b.min) + ", " + num(*b.max) + "]";
  if (b.min) return ">= " + num(*b.min);
  if (b.max) return "<= " + num(*b.max);
  return "any";
}

std::string oneOf(const std::vector<std::string>& v) {
  std::string s = "one of ";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

const json* lookup(const json& j, const std::string& path) {
  const json* cur = &j;
  size_t start = 0;
  while (true) {
    const size_t dot = path.find('.', start);
    const std::string key =
        path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur->is_object() || !cur->contains(key)) return nullptr;
    cur = &(*cur)[key];
    if (dot == std::string::npos) return cur;
    start = dot + 1;
  }
}

/// Collects violations up to the limit.
struct Out {
  std::vector<link::ParamViolation>& v;
  std::size_t limit;
  bool full() const { return v.size() >= limit; }
  void add(link::ParamViolation x) {
    if (!full()) v.push_back(std::move(x));
  }
};

std::string shown(const json& v) {
  const std::string t = link::dumpJson(v);
  return t.size() <= 200 ? t : shortJson(v);
}

/// Equality of `up` with `own` at `name`, element by element (arrays of the same length and
/// objects recursively), each difference a violation naming the element.
void compareEqual(const json* up, const json* own, const std::string& name, const OwnRule& rule,
                  Out& out) {
  if (out.full()) return;
  const json null;
  const json& u = up ? *up : null;
  const json& o = own ? *own : null;
  if (u.is_array() && o.is_array() && u.size() == o.size()) {
    for (std::size_t i = 0; i < u.size(); ++i)
      compareEqual(&u[i], &o[i], name + "[" + std::to_string(i) + "]", rule, out);
    return;
  }
  if (u.is_object() && o.is_object()) {
    for (auto it = o.begin(); it != o.end(); ++it)
      compareEqual(u.contains(it.key()) ? &u[it.key()] : nullptr, &it.value(),
                   name + "." + it.key(), rule, out);
    for (auto it = u.begin(); it != u.end(); ++it)
      if (!o.contains(it.key()))
        compareEqual(&it.value(), nullptr, name + "." + it.key(), rule, out);
    return;
  }
  if (u == o) return;
  std::string ownText = shown(o);
  if (u.is_array() && o.is_array())
    ownText = std::to_string(o.size()) + " elements, got " + std::to_string(u.size());
  const std::string bound = "= the controller's own " + ownText + " (" + rule.why + ")";
  out.add(makeViolation(name, bound, link::dumpJson(u),
                        "expected " + name + " equal to the controller's own " + ownText + " (" +
                            rule.why + "), got " + shown(u)));
}

/// One number against a limit taken from the controller's own set.
void compareLimit(const json& u, const json& o, const std::string& name, const OwnRule& rule,
                  Out& out) {
  if (u.is_array() && o.is_array() && u.size() == o.size()) {
    for (std::size_t i = 0; i < u.size(); ++i)
      compareLimit(u[i], o[i], name + "[" + std::to_string(i) + "]", rule, out);
    return;
  }
  if (!u.is_number() || !o.is_number()) {
    compareEqual(&u, &o, name, rule, out);
    return;
  }
  const double x = u.get<double>(), lim = o.get<double>();
  const bool atMost = rule.kind == OwnRule::Kind::kAtMost;
  if (atMost ? x <= lim : x >= lim) return;
  const std::string bound =
      std::string(atMost ? "<= " : ">= ") + num(lim) + " (the controller's own: " + rule.why + ")";
  out.add(makeViolation(name, bound, link::dumpJson(u),
                        "expected " + name + (atMost ? " at most " : " at least ") + num(lim) +
                            ", the controller's own (" + rule.why + "), got " + num(x)));
}

link::ParamViolation fromParamError(const ParamError& e) {
  return makeViolation(e.field(), e.bound(), e.value(), e.what());
}

}  // namespace

link::ParamViolation makeViolation(std::string_view field, std::string_view bound,
                                   std::string_view valueText, std::string_view message) {
  link::ParamViolation v;
  v.field = validText(field, kTextMax);
  v.bound = validText(bound, kTextMax);
  v.message = validText(message, kTextMax);
  if (v.message.empty()) v.message = "expected a valid parameter set";
  std::string value;
  if (valueText.size() <= kTextMax) {
    if (const auto parsed = link::parseJsonStrict(valueText, "value")) {
      value = link::dumpJson(parsed.value());
    }
  }
  if (value.empty() || value.size() > kTextMax) {
    std::string s = validText(valueText, kTextMax - 2);
    value = link::dumpJson(json(s));
    while (value.size() > kTextMax) {  // escapes (\u00xx) make the JSON string longer
      s = clipUtf8(s, s.size() / 2);
      value = link::dumpJson(json(s));
    }
  }
  v.value = value;
  return v;
}

const std::vector<OwnRule>& ownRules() {
  using K = OwnRule::Kind;
  static const std::vector<OwnRule> rules{
      {"robot.A", K::kEqual, "the robot's geometry"},
      {"robot.crank", K::kEqual, "the robot's geometry"},
      {"robot.rod", K::kEqual, "the robot's geometry"},
      {"robot.working_mode", K::kEqual, "the robot's geometry"},
      {"robot.assembly_mode", K::kEqual, "the robot's geometry"},
      {"robot.masses", K::kEqual, "the robot's masses"},
      {"robot.I_m", K::kEqual, "the robot's masses"},
      {"robot.gravity", K::kEqual, "the robot's gravity"},
      {"robot.tau_max", K::kAtMost, "the robot's torque limits"},
      {"robot.min_leg_sin", K::kAtLeast, "the singularity margins"},
      {"robot.min_rod_sin", K::kAtLeast, "the singularity margins"},
      {"simulation.diverge_error", K::kAtMost, "the divergence bound"},
      {"controller.Ts", K::kEqual, "the control loop's sample time"},
      {"plant.type", K::kEqual, "the robot behind this controller"},
  };
  return rules;
}

EnvelopeConfig EnvelopeConfig::builtin() {
  EnvelopeConfig e;
  e.fields = {
      {"anti_windup.T1", {1e-4, 0.1}},        {"anti_windup.T2", {1e-5, 0.05}},
      {"anti_windup.T_t", {1e-4, 0.1}},       {"anti_windup.gamma_max", {0.0, 100.0}},
      {"saturation.u_max", {0.1, 100.0}},     {"robot.tau_max", {0.1, std::nullopt}},
      {"controller.D", {0.3, 2.0}},           {"controller.T_el", {1e-4, 1e-2}},
      {"scenario.speed_factor", {0.05, 4.0}}, {"plant.substeps", {1.0, 8.0}},
  };
  e.modes = enumNames<AwMode>();
  e.plants = {"model", "bullet"};
  return e;
}

EnvelopeConfig EnvelopeConfig::fromFile(const std::string& path) {
  // The bounded reader and the strict, non-recursive parser of parameter files: a FIFO, a huge
  // or deep file and a duplicate key are refused naming the file (and the line).
  const json j = parseJsonText(readBoundedTextFile(path, "envelope file"), path);
  if (!j.is_object()) throw Error("envelope " + path + ": expected a JSON object");
  EnvelopeConfig e;
  for (const auto& [key, value] : j.items()) {
    if (key == "fields") {
      if (!value.is_object())
        throw Error("envelope " + path + ": expected 'fields' to be an object");
      for (const auto& [field, b] : value.items()) {
        FieldBound fb;
        if (!b.is_object())
          throw Error("envelope " + path + ": expected fields." + field + " to be an object");
        for (const auto& [k, v] : b.items()) {
          if (!v.is_number())
            throw Error("envelope " + path + ": expected fields." + field + "." + k +
                        " to be a number");
          if (k == "min")
            fb.min = v.get<double>();
          else if (k == "max")
            fb.max = v.get<double>();
          else
            throw Error("envelope " + path + ": expected min or max in fields." + field + ", got " +
                        k);
        }
        e.fields[field] = fb;
      }
    } else if (key == "modes" || key == "plants") {
      if (!value.is_array())
        throw Error("envelope " + path + ": expected '" + key + "' to be an array");
      auto& out = key == "modes" ? e.modes : e.plants;
      for (const auto& s : value) {
        if (!s.is_string()) throw Error("envelope " + path + ": expected strings in '" + key + "'");
        out.push_back(s.get<std::string>());
      }
    } else {
      throw Error("envelope " + path + ": expected fields, modes or plants, got '" + key + "'");
    }
  }
  if (e.modes.empty()) e.modes = enumNames<AwMode>();
  if (e.plants.empty()) e.plants = {"model", "bullet"};
  return e;
}

std::vector<link::ParamViolation> checkEnvelope(const ParamSet& uploaded,
                                                const ParamSet& controllerOwn,
                                                const EnvelopeConfig& config, std::size_t limit) {
  std::vector<link::ParamViolation> list;
  Out out{list, limit};
  if (!uploaded.scenario.file.empty()) {
    out.add(makeViolation(
        "scenario.file", "empty (send the scenario inline: start and segments)",
        link::dumpJson(json(validText(uploaded.scenario.file, kTextMax))),
        "expected no scenario.file (the controller opens no file named by a client; send the "
        "scenario inline), got a file name"));
  }
  const json up = toJson(uploaded), own = toJson(controllerOwn);
  for (const OwnRule& r : ownRules()) {
    if (out.full()) break;
    const json* u = lookup(up, r.path);
    const json* o = lookup(own, r.path);
    if (r.kind == OwnRule::Kind::kEqual || !u || !o)
      compareEqual(u, o, r.path, r, out);
    else
      compareLimit(*u, *o, r.path, r, out);
  }
  for (const auto& [field, b] : config.fields) {
    if (out.full()) break;
    const json* v = lookup(up, field);
    if (!v) continue;
    std::vector<std::pair<std::string, const json*>> items;
    if (v->is_array()) {
      for (size_t i = 0; i < v->size(); ++i)
        items.emplace_back(field + "[" + std::to_string(i) + "]", &(*v)[i]);
    } else {
      items.emplace_back(field, v);
    }
    for (const auto& [name, item] : items) {
      if (!item->is_number()) continue;
      const double x = item->get<double>();
      if ((b.min && x < *b.min) || (b.max && x > *b.max)) {
        out.add(makeViolation(name, boundText(b), link::dumpJson(*item),
                              "expected " + name + " in the controller's envelope " + boundText(b) +
                                  ", got " + num(x)));
      }
    }
  }
  const std::string& mode = name(uploaded.anti_windup.mode);
  if (std::find(config.modes.begin(), config.modes.end(), mode) == config.modes.end())
    out.add(makeViolation("anti_windup.mode", oneOf(config.modes), link::dumpJson(json(mode)),
                          "expected anti_windup.mode " + oneOf(config.modes) + ", got " + mode));
  const std::string& plant = name(uploaded.plant.type);
  if (std::find(config.plants.begin(), config.plants.end(), plant) == config.plants.end())
    out.add(makeViolation("plant.type", oneOf(config.plants), link::dumpJson(json(plant)),
                          "expected plant.type " + oneOf(config.plants) + ", got " + plant));
  return list;
}

std::vector<link::ParamViolation> checkUpload(std::string_view text, const ParamSet& controllerOwn,
                                              const EnvelopeConfig& config, ParamSet& accepted) {
  std::vector<link::ParamViolation> list;
  ParamSet p;
  try {
    p = readParamsJson(parseJsonText(std::string(text), "SET_PARAMS"));
  } catch (const ParamError& e) {
    list.push_back(fromParamError(e));
    return list;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    list.push_back(makeViolation("", "a valid parameter set", "null", e.what()));
    return list;
  }
  for (const ParamError& e : validateAll(p, link::kMaxViolations))
    list.push_back(fromParamError(e));
  // The scenario against the workspace, only for a set the engine accepts and that carries its
  // scenario inline (a file name is an envelope violation; no file is ever opened).
  if (list.empty() && p.scenario.file.empty()) {
    try {
      Trajectory::fromScenario(p.scenario).check(FiveBar(p.robot));
    } catch (const ParamError& e) {
      list.push_back(fromParamError(e));
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      list.push_back(makeViolation("scenario", "inside the robot's workspace", "null", e.what()));
    }
  }
  const std::size_t room = link::kMaxViolations - std::min(list.size(), link::kMaxViolations);
  if (room > 0)
    for (auto& v : checkEnvelope(p, controllerOwn, config, room)) list.push_back(std::move(v));
  if (list.empty()) accepted = std::move(p);
  return list;
}

}  // namespace fivebar::controller
