// Export of a parameter set for real controllers: dispatch, the json format, the shared export
// metadata (format version, units, hash, derived design) and the importer (json, yaml).
#include "core/io/export.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <regex>
#include <stdexcept>

#include "core/common/error.hpp"
#include "core/control/anti_windup.hpp"
#include "core/io/export_detail.hpp"
#include "core/params/param_json.hpp"
#include "core/params/schema.hpp"

namespace fivebar {

using nlohmann::json;

namespace export_detail {

std::string show(const json& v) {
  return shortJson(v);
}

std::string unitOf(const std::string& path) {
  for (const auto& [k, u] : exportUnits())
    if (k == path) return u;
  return {};
}

}  // namespace export_detail

namespace {

using export_detail::show;

json coeffs(const DiscreteTf& d) {
  return {{"b", d.b}, {"a", d.a}};
}

bool close(double expected, double got) {
  // The design is recomputed from the imported parameters: allow for another compiler's
  // rounding, not for another value.
  return expected == got ||
         std::abs(expected - got) <= 1e-9 * std::max({std::abs(expected), std::abs(got), 1e-12});
}

/// Checks `got` against `expected` (the export block recomputed from the imported set) and
/// names the first difference by its dotted path.
void compareTree(const json& expected, const json& got, const std::string& path) {
  if (expected.is_object()) {
    if (!got.is_object()) throw ParamError(path, "an object", show(got));
    for (auto it = got.begin(); it != got.end(); ++it)
      if (!expected.contains(it.key())) {
        std::string known;
        for (auto e = expected.begin(); e != expected.end(); ++e)
          known += (known.empty() ? "" : ", ") + e.key();
        throw ParamError(path + "." + shortText(it.key()), "a known field (" + known + ")",
                         "unknown field \"" + shortText(it.key()) + "\"");
      }
    for (auto it = expected.begin(); it != expected.end(); ++it) {
      if (!got.contains(it.key()))
        throw ParamError(path + "." + it.key(), "present (" + show(it.value()) + ")", "nothing");
      compareTree(it.value(), got.at(it.key()), path + "." + it.key());
    }
    return;
  }
  if (expected.is_array()) {
    if (!got.is_array() || got.size() != expected.size())
      throw ParamError(path, "an array of " + std::to_string(expected.size()) + " entries",
                       show(got));
    for (size_t i = 0; i < expected.size(); ++i)
      compareTree(expected[i], got[i], path + "[" + std::to_string(i) + "]");
    return;
  }
  if (expected.is_number()) {
    if (!got.is_number()) throw ParamError(path, "a number", show(got));
    if (expected.is_number_integer() && !got.is_number_integer())
      throw ParamError(path, "an integer", show(got));
    if (!close(expected.get<double>(), got.get<double>()))
      throw ParamError(path, show(expected) + " (derived from the imported parameters)", show(got),
                       "the derived values do not belong to these parameters; delete the export "
                       "block to import them");
    return;
  }
  if (expected != got) throw ParamError(path, show(expected), show(got));
}

/// The studio's tree plus an optional "export" key: checks the key's format and version,
/// reads the parameters strictly, then checks the hash and the derived values.
ParamSet importTree(json tree) {
  if (!tree.is_object()) throw ParamError("(top level)", "an object", show(tree));
  const bool hasExport = tree.contains("export");
  json exp;
  if (hasExport) {
    exp = tree.at("export");
    tree.erase("export");
    if (!exp.is_object()) throw ParamError("export", "an object", show(exp));
    if (!exp.contains("format") || exp.at("format") != "fivebar-export")
      throw ParamError("export.format", "\"fivebar-export\"",
                       exp.contains("format") ? show(exp.at("format")) : "nothing");
    if (!exp.contains("version") || !exp.at("version").is_number_integer() ||
        exp.at("version").get<long long>() != kExportFormatVersion)
      throw ParamError(
          "export.version", std::to_string(kExportFormatVersion),
          exp.contains("version") ? show(exp.at("version")) : "nothing",
          "this build reads export format version " + std::to_string(kExportFormatVersion));
  }
  ParamSet p = paramsFromJson(tree);
  if (hasExport) {
    const json expected = exportMetadata(p);
    const std::string hash = expected.at("params_hash").get<std::string>();
    if (!exp.contains("params_hash"))
      throw ParamError("export.params_hash", "the hash of the parameters (" + hash + ")",
                       "nothing");
    if (exp.at("params_hash") != hash)
      throw ParamError("export.params_hash", "the hash of the imported parameters (" + hash + ")",
                       show(exp.at("params_hash")),
                       "the parameters were changed after the export; delete the export block to "
                       "import the edited set");
    compareTree(expected, exp, "export");
  }
  return p;
}

}  // namespace

const std::vector<std::string>& exportFormats() {
  static const std::vector<std::string> f{"json", "c", "octave", "yaml"};
  return f;
}

std::string exactLiteral(double v) {
  if (!std::isfinite(v)) throw std::invalid_argument("exactLiteral: not a finite number");
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back as v
  std::string s(buf, r.ptr);
  const auto e = s.find('e');
  if (e == std::string::npos) {
    if (s.find('.') == std::string::npos) s += ".0";
  } else if (s.find('.') == std::string::npos) {
    s.insert(e, ".0");
  }
  return s;
}

const std::vector<std::pair<std::string, std::string>>& exportUnits() {
  // The parameters' units come from the schema (every number, pair and point; "1" for a
  // dimensionless one; list elements as "robot.masses.m"), the derived design's are the
  // export's own.
  static const std::vector<std::pair<std::string, std::string>> u = [] {
    std::vector<std::pair<std::string, std::string>> v;
    for (const FieldSpec* f : schemaFields()) {
      if (f->type != FieldType::Number && f->type != FieldType::Pair &&
          f->type != FieldType::Point && f->type != FieldType::PointPair)
        continue;
      std::string path = f->path;
      if (const size_t b = path.find("[]."); b != std::string::npos) path.replace(b, 3, ".");
      v.emplace_back(path, f->unit.empty() ? "1" : f->unit);
    }
    const std::vector<std::pair<std::string, std::string>> design{
        {"export.design.V1", "1/s"},      {"export.design.T_I", "s"},
        {"export.design.V2", "1/s"},      {"export.design.T_R", "s"},
        {"export.design.T_L", "s"},       {"export.design.L_v_inf", "1"},
        {"export.design.Ts", "s"},        {"export.design.l0", "1"},
        {"export.design.K_vel.b", "1/s"}, {"export.design.K_vel.a", "1"},
        {"export.design.K_pos.b", "1/s"}, {"export.design.K_pos.a", "1"},
        {"export.design.K_A.b", "s"},     {"export.design.K_A.a", "1"},
    };
    v.insert(v.end(), design.begin(), design.end());
    return v;
  }();
  return u;
}

ExportDesign exportDesign(const ParamSet& p) {
  ExportDesign d;
  d.axis = AxisDesign(p.controller.D, p.controller.T_el, p.anti_windup.T1, p.anti_windup.T2);
  d.discretization = p.controller.discretization;
  d.Ts = p.controller.Ts;
  d.kvel = discretize(d.axis.Kvel(), d.Ts, d.discretization);  // eq. (11)
  d.kpos = discretize(d.axis.Kpos(), d.Ts, d.discretization);  // eq. (11)
  d.ka = discretize(d.axis.KA(), d.Ts, d.discretization);      // eq. (13c), (14), K_D = 0
  const double g = d.kvel.b[0] * d.ka.b[0];
  d.l0 = g / (1 + g);
  return d;
}

json exportMetadata(const ParamSet& p) {
  const ExportDesign d = exportDesign(p);
  json units = json::object();
  for (const auto& [k, u] : exportUnits()) units[k] = u;
  return {
      {"format", "fivebar-export"},
      {"version", kExportFormatVersion},
      {"params_hash", paramsHash(p)},
      {"units", units},
      {"design",
       {{"V1", d.axis.c.V1},
        {"T_I", d.axis.c.T_I},
        {"V2", d.axis.c.V2},
        {"T_R", d.axis.c.T_R},
        {"T_L", d.axis.c.T_L},
        {"L_v_inf", d.axis.LvInf()},
        {"discretization", d.discretization},
        {"Ts", d.Ts},
        {"l0", d.l0},
        {"K_vel", coeffs(d.kvel)},
        {"K_pos", coeffs(d.kpos)},
        {"K_A", coeffs(d.ka)}}},
  };
}

std::string exportParams(const ParamSet& p, const std::string& format) {
  if (std::find(exportFormats().begin(), exportFormats().end(), format) == exportFormats().end())
    throw ParamError("format", "one of json, c, octave, yaml", "\"" + format + "\"");
  validate(p);
  if (format == "c") return export_detail::cHeader(p);
  if (format == "octave") return export_detail::octaveScript(p);
  json tree = toJson(p);
  tree["export"] = exportMetadata(p);
  if (format == "json") return tree.dump(2) + "\n";
  const std::string header =
      "FIVEBAR Anti-Windup Studio: parameter set for a ROS 2 controller node\n"
      "(fivebar export --format yaml), export format version " +
      std::to_string(kExportFormatVersion) +
      ".\n"
      "Parameter set hash (SHA-256 of its canonical JSON): " +
      paramsHash(p) +
      "\n"
      "Units: SI, after each value and under export.units. The nested arrays of the studio's\n"
      "format are flattened into parallel arrays (robot.A.x/y, robot.masses.*, "
      "scenario.segments.*).\n"
      "export.design holds the derived values a controller runs: eq. (12) V1, T_I, V2, T_R, T_L;\n"
      "the filters K_vel, K_pos (eq. 11) and K_A (eq. 13c, 14) at Ts as b/a in z^-1 (a[0] = 1).\n"
      "Import: fivebar import --format yaml. After editing a value, delete the export block.";
  return yamlFromTree(tree, header);
}

namespace {

std::string withLine(const ParamError& e, int line) {
  const std::string at = "yaml line " + std::to_string(line);
  return e.detail().empty() ? at : e.detail() + "; " + at;
}

}  // namespace

ParamSet importParams(const std::string& text, const std::string& format) {
  if (format == "json") return importTree(parseJsonText(text, "json"));
  if (format == "yaml") {
    std::map<std::string, int> lines;
    const json tree = treeFromYaml(text, &lines);
    try {
      return importTree(tree);
    } catch (const ParamError& e) {
      // A type or bound error found after parsing: name the line the field was written on.
      // The YAML holds the ROS 2 shape: "robot.masses[2].m" is written as "robot.masses.m[2]",
      // "scenario.segments[1].to" as "scenario.segments.to_x[1]" and "...to_y[1]".
      const std::string f = e.field();
      std::vector<std::string> candidates{f};
      static const std::regex listField(R"(^(.*)\[(\d+)\]\.([A-Za-z_]+)(\[\d+\])?$)");
      std::smatch m;
      if (std::regex_match(f, m, listField)) {
        for (const char* suffix : {"", "_x", "_y"})
          candidates.push_back(m[1].str() + "." + m[3].str() + suffix + "[" + m[2].str() + "]");
      }
      const std::string noIndex = std::regex_replace(f, std::regex(R"(\[\d+\])"), "");
      candidates.push_back(noIndex);
      for (const std::string& c : candidates)
        if (const auto it = lines.find(c); it != lines.end())
          throw ParamError(e.field(), e.bound(), e.value(), withLine(e, it->second));
      for (const auto& [path, line] : lines)  // robot.A[0] -> robot.A.x[0]
        if (path.rfind(noIndex + ".", 0) == 0 || path.rfind(noIndex + "[", 0) == 0)
          throw ParamError(e.field(), e.bound(), e.value(), withLine(e, line));
      throw;
    }
  }
  throw ParamError("format", "one of json, yaml", "\"" + format + "\"");
}

}  // namespace fivebar
