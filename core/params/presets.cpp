#include "core/params/presets.hpp"

#include "core/common/error.hpp"
#include "core/params/param_json.hpp"

namespace fivebar {

using nlohmann::json;

const std::vector<Preset>& presets() {
  // The built-in scenarios at their own speed with the paper's saturation (section V), and one
  // without any saturation (the linear reference of every comparison).
  static const std::vector<Preset> p = [] {
    const json paperSat{{"u_max", {25.0, 25.0}}, {"mode", "static"}};
    const json tau = toJson(ParamSet{})["robot"]["tau_max"];
    const auto scenario = [&](const char* builtin) {
      return json{{"scenario", {{"builtin", builtin}, {"file", nullptr}, {"speed_factor", 1.0}}},
                  {"saturation", paperSat},
                  {"robot", {{"tau_max", tau}}}};
    };
    return std::vector<Preset>{
        {"paper", "the paper's experiment",
         "the paper's scenario (part 2 at 1.1 x the bound) with u_max = 25 m/s^2 per axis (section "
         "V, Fig. 8-14)",
         scenario("paper")},
        {"mild", "mild", "the paper's path slower (0.8 x the bound): nothing saturates",
         scenario("mild")},
        {"severe", "severe overload",
         "the paper's path faster (1.6 x the bound): both anti-windup modes overshoot",
         scenario("severe")},
        {"nosat", "no saturation",
         "u_max and tau_max at 1e6: nothing saturates, every mode runs as the linear cascade",
         json{{"saturation", {{"u_max", {1e6, 1e6}}, {"mode", "static"}}},
              {"robot", {{"tau_max", {1e6, 1e6}}}}}},
    };
  }();
  return p;
}

const Preset* findPreset(const std::string& name) {
  for (const Preset& p : presets())
    if (p.name == name) return &p;
  return nullptr;
}

ParamSet applyPreset(const ParamSet& p, const std::string& name) {
  const Preset* pr = findPreset(name);
  if (!pr) {
    std::string names;
    for (const Preset& q : presets()) names += (names.empty() ? "" : ", ") + q.name;
    throw ParamError("preset", "one of " + names, "\"" + name + "\"");
  }
  json j = toJson(p);
  j.merge_patch(pr->patch);
  return paramsFromJson(j);
}

}  // namespace fivebar
