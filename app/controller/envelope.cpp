#include "app/controller/envelope.hpp"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/io/param_files.hpp"
#include "core/params/param_json.hpp"

namespace fivebar::controller {

namespace {

std::string num(double v) {
  return nlohmann::json(v).dump();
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

const nlohmann::json* lookup(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* cur = &j;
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

}  // namespace

Envelope Envelope::builtin() {
  Envelope e;
  e.fields = {
      {"anti_windup.T1", {1e-4, 0.1}},        {"anti_windup.T2", {1e-5, 0.05}},
      {"anti_windup.T_t", {1e-4, 0.1}},       {"anti_windup.gamma_max", {0.0, 100.0}},
      {"saturation.u_max", {0.1, 100.0}},     {"robot.tau_max", {0.1, 20.0}},
      {"controller.D", {0.3, 2.0}},           {"controller.T_el", {1e-4, 1e-2}},
      {"scenario.speed_factor", {0.05, 4.0}}, {"plant.substeps", {1.0, 8.0}},
  };
  e.modes = enumNames<AwMode>();
  e.plants = {"model", "bullet"};
  return e;
}

Envelope Envelope::fromFile(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readTextFile(path));
  } catch (const nlohmann::json::exception& ex) {
    throw Error("envelope " + path + ": " + ex.what());
  }
  if (!j.is_object()) throw Error("envelope " + path + ": expected a JSON object");
  Envelope e;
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

std::vector<link::ParamViolation> Envelope::check(const ParamSet& p) const {
  std::vector<link::ParamViolation> out;
  const nlohmann::json j = toJson(p);
  for (const auto& [field, b] : fields) {
    const nlohmann::json* v = lookup(j, field);
    if (!v) continue;
    std::vector<std::pair<std::string, const nlohmann::json*>> items;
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
        out.push_back({name, boundText(b), item->dump(),
                       "expected " + name + " in the controller's envelope " + boundText(b) +
                           ", got " + item->dump()});
      }
    }
  }
  const std::string& mode = name(p.anti_windup.mode);
  if (std::find(modes.begin(), modes.end(), mode) == modes.end())
    out.push_back({"anti_windup.mode", oneOf(modes), nlohmann::json(mode).dump(),
                   "expected anti_windup.mode " + oneOf(modes) + ", got " + mode});
  const std::string& plant = name(p.plant.type);
  if (std::find(plants.begin(), plants.end(), plant) == plants.end())
    out.push_back({"plant.type", oneOf(plants), nlohmann::json(plant).dump(),
                   "expected plant.type " + oneOf(plants) + ", got " + plant});
  return out;
}

}  // namespace fivebar::controller
