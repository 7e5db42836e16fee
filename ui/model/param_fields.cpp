#include "ui/model/param_fields.h"

#include <QMap>
#include <QRegularExpression>
#include <cmath>

#include "core/common/error.hpp"
#include "core/params/schema.hpp"
#include "ui/model/sweep_worker.h"

namespace fivebar::ui {
namespace {

QString q(const std::string& s) {
  return QString::fromStdString(s);
}

const FieldSpec& spec(const char* path) {
  const FieldSpec* f = findFieldSpec(path);
  if (!f) throw Error(std::string("param_fields: no schema row for ") + path);
  return *f;
}

/// The schema's own words for a tooltip: "controller.D: <meaning> (eq. (12)); in [0.05, 10]".
QString schemaTooltip(const FieldSpec& f, const QString& extra) {
  QString t = q(f.path) + ": " + q(f.meaning);
  if (!f.equation.empty()) t += " (" + q(f.equation) + ")";
  if (f.type != FieldType::Enum && f.type != FieldType::Flag) {
    t += "; " + q(f.boundText());
    for (const CrossBound& c : f.cross) t += QString(c.strict ? ", < " : ", <= ") + q(c.other);
  }
  if (!extra.isEmpty()) t += "\n" + extra;
  return t;
}

/// A numeric field: unit, domain (what can be typed), meaning and equation from the schema; the
/// studio adds the label markup, the display unit and scale, the slider span and its scale.
/// `path` may name a pair's element ("saturation.u_max[0]"); `both` sets both elements of a pair
/// at once (robot.tau_max: one slider for both motors).
ParamField number(const char* path, QString group, QString label, QString unit, double scale,
                  double sliderMin, double sliderMax, bool log, int decimals, QString extra = {},
                  bool both = false) {
  const std::string key = path;
  const FieldSpec& f = spec(path);
  ParamField r;
  r.kind = FieldKind::Number;
  r.key = q(key);
  r.group = std::move(group);
  r.label = std::move(label);
  r.unit = unit.isEmpty() ? (f.unit.empty() ? QString() : q(f.unit)) : unit;
  r.scale = scale;
  r.sliderMin = sliderMin;
  r.sliderMax = sliderMax;
  // The domain: the schema's bounds in display units (an open bound: the least step the editor
  // shows inside it; an unbounded side: 1e6 display units).
  const double step = std::pow(10.0, -decimals), big = 1e6;
  r.spinMin = std::isfinite(f.lo) ? f.lo * scale + (f.loOpen ? step : 0.0) : -big;
  r.spinMax =
      std::isfinite(f.hi) ? f.hi * scale - (f.hiOpen ? step : 0.0) : std::max(big, sliderMax);
  r.logScale = log;
  r.decimals = decimals;
  r.tooltip = schemaTooltip(f, extra);
  r.get = [key](const ParamSet& p) { return getNumber(p, key); };
  if (both)
    r.set = [key](ParamSet& p, double x) { setValue(p, key, nlohmann::json::array({x, x})); };
  else
    r.set = [key](ParamSet& p, double x) { setNumber(p, key, x); };
  if (both) r.get = [key](const ParamSet& p) { return getNumber(p, key + "[0]"); };
  return r;
}

/// An enum field: the values are the schema's names; the studio adds their labels.
ParamField choice(const char* path, QString group, QString label, QStringList labels,
                  QString extra = {}) {
  const std::string key = path;
  const FieldSpec& f = spec(path);
  ParamField r;
  r.kind = FieldKind::Choice;
  r.key = q(key);
  r.group = std::move(group);
  r.label = std::move(label);
  for (const std::string& n : f.names) r.choices << q(n);
  r.choiceLabels = labels.size() == r.choices.size() ? labels : r.choices;
  r.tooltip = schemaTooltip(f, extra);
  r.getChoice = [key](const ParamSet& p) { return q(getValue(p, key).get<std::string>()); };
  r.setChoice = [key](ParamSet& p, const QString& s) { setValue(p, key, s.toStdString()); };
  return r;
}

ParamField flag(const char* path, QString group, QString label, QString extra = {}) {
  const std::string key = path;
  ParamField r;
  r.kind = FieldKind::Flag;
  r.key = q(key);
  r.group = std::move(group);
  r.label = std::move(label);
  r.tooltip = schemaTooltip(spec(path), extra);
  r.getFlag = [key](const ParamSet& p) { return getValue(p, key).get<bool>(); };
  r.setFlag = [key](ParamSet& p, bool on) { setValue(p, key, on); };
  return r;
}

std::vector<ParamField> build() {
  std::vector<ParamField> v;
  const QString C = "Controller", A = "Anti-windup", S = "Saturation", Sc = "Scenario", P = "Plant";

  // ---- Controller (eq. 10-12) ----
  v.push_back(number("controller.D", C, "D", "", 1, 0.2, 3, false, 3));
  v.push_back(number("controller.T_el", C, "T<sub>el</sub>", "ms", 1e3, 0.1, 20, true, 3));
  v.push_back(number("controller.Ts", C, "T<sub>s</sub>", "ms", 1e3, 0.02, 2, true, 3));

  // ---- Anti-windup (eq. 13-25) ----
  v.push_back(choice(
      "anti_windup.mode", A, "Focus mode", {},
      "The mode whose mechanism is drawn and whose saturation and harmonic-balance verdict the "
      "status bar shows"));
  v.push_back(number("anti_windup.T1", A, "T<sub>1</sub>", "ms", 1e3, 0.5, 100, true, 3,
                     "Changes no path metric (a flat direction of a sweep): " +
                         flatDirectionWhy("anti_windup.T1") + "."));
  v.push_back(number("anti_windup.T2", A, "T<sub>2</sub>", "ms", 1e3, 0.1, 50, true, 3));
  v.push_back(choice("anti_windup.gamma_rest", A, "γ at rest", {"zero (paper)", "last direction"}));
  v.push_back(choice("anti_windup.k_select", A, "Axis k", {"largest overload", "dominant motion"}));
  v.push_back(number("anti_windup.gamma_max", A, "γ<sub>max</sub>", "", 1, 1, 1000, true, 2));
  v.push_back(number("anti_windup.T_t", A, "T<sub>t</sub>", "ms", 1e3, 0.5, 100, true, 3));

  // ---- Saturation (eq. 15, 24) ----
  v.push_back(number("saturation.u_max[0]", S, "u<sub>max,x</sub>", "m/s²", 1, 1, 100, true, 2,
                     "the x axis"));
  v.push_back(number("saturation.u_max[1]", S, "u<sub>max,y</sub>", "m/s²", 1, 1, 100, true, 2,
                     "the y axis"));
  v.push_back(number("robot.tau_max", S, "τ<sub>max</sub>", "N m", 1, 1, 60, true, 2,
                     "one value for both motors", true));
  {
    // The torque bound as a switch: on = saturation.mode torque (eq. 24), off = static.
    ParamField f =
        flag("saturation.mode", S, "Torque bound, eq. (24)",
             "on: u_max from tau_max at the current state by eq. (24), u_max = M_x^-1 (G tau_max - "
             "C_x xdot - eta_x); u_max then only sets the shape");
    f.tooltip = schemaTooltip(spec("saturation.mode"), f.tooltip.section('\n', 1));
    f.getFlag = [](const ParamSet& p) { return p.saturation.mode == SaturationMode::Torque; };
    f.setFlag = [](ParamSet& p, bool on) {
      p.saturation.mode = on ? SaturationMode::Torque : SaturationMode::Static;
    };
    v.push_back(f);
  }

  // ---- Scenario ----
  {
    ParamField f =
        choice("scenario.builtin", Sc, "Trajectory",
               {"paper's experiment", "mild (no saturation)", "severe overload",
                "45 deg line, both axes saturated", "custom segments"},
               "The reference trajectory {x_ref, xdot_ref, xddot_ref} (section IV-B): the paper's "
               "two-part "
               "experiment (Fig. 8, 9), a mild or a severe overload of part 2, or a scenario file");
    f.setChoice = [](ParamSet& p, const QString& s) {
      setValue(p, "scenario.builtin", s.toStdString());
      p.scenario.file.clear();
    };
    v.push_back(f);
  }
  v.push_back(number("scenario.speed_factor", Sc, "Speed factor", "×", 1, 0.1, 10, true, 3));

  // ---- Plant ----
  v.push_back(
      choice("plant.type", P, "Plant", {"ideal (eq. 10)", "model (eq. 5a)", "Bullet multibody"}));
  v.push_back(number("plant.T_el", P, "T<sub>el</sub> (real)", "ms", 1e3, 0.1, 20, true, 3));
  v.push_back(number("plant.mismatch.payload", P, "Payload", "kg", 1, 0, 2, false, 3));
  v.push_back(
      number("plant.mismatch.crank_mass_scale", P, "Crank masses", "×", 1, 0.25, 3, false, 3));
  v.push_back(number("plant.mismatch.rod_mass_scale", P, "Rod masses", "×", 1, 0.25, 3, false, 3));
  v.push_back(
      number("plant.mismatch.rotor_inertia_scale", P, "Rotor inertia", "×", 1, 0.25, 3, false, 3));
  v.push_back(number("plant.mismatch.viscous_active", P, "Motor viscous", "N m s/rad", 1, 0, 0.2,
                     false, 4));
  v.push_back(
      number("plant.mismatch.coulomb_active", P, "Motor Coulomb", "N m", 1, 0, 2, false, 3));
  v.push_back(number("plant.mismatch.viscous_passive", P, "Elbow viscous", "N m s/rad", 1, 0, 0.2,
                     false, 4));
  v.push_back(
      number("plant.mismatch.coulomb_passive", P, "Elbow Coulomb", "N m", 1, 0, 2, false, 3));

  // ---- Governor (beyond the paper: docs/governor.md) ----
  const QString G = kGovernorGroup;
  v.push_back(flag("governor.enabled", G, "Path-speed governor",
                   "Run > Governor switches it too; the reference then runs along the same path "
                   "at the path speed sdot(t) plotted under the positions"));
  v.push_back(choice("governor.method", G, "Method",
                     {"online (saturation depth, error)", "look-ahead (known path)"}));
  v.push_back(number("governor.reserve", G, "Reserve", "", 1, 0, 0.6, false, 3, "look-ahead only"));
  v.push_back(number("governor.sddot_max", G, "dṡ/dt<sub>max</sub>", "1/s", 1, 1, 200, true, 2));
  v.push_back(number("governor.sdot_min", G, "ṡ<sub>min</sub>", "", 1, 0.01, 1, true, 3));
  v.push_back(number("governor.gain_sat", G, "Gain, depth", "", 1, 0, 20, false, 2, "online only"));
  v.push_back(
      number("governor.gain_err", G, "Gain, error", "1/m", 1, 0, 10000, false, 0, "online only"));
  v.push_back(
      number("governor.error_free", G, "Free error", "mm", 1e3, 0, 5, false, 3, "online only"));
  return v;
}

}  // namespace

const std::vector<ParamField>& paramFields() {
  static const std::vector<ParamField> fields = build();
  return fields;
}

const ParamField* findField(const QString& key) {
  for (const auto& f : paramFields())
    if (f.key == key) return &f;
  return nullptr;
}

QString fieldForError(const QString& errorField) {
  if (findField(errorField)) return errorField;
  // robot.tau_max[1] -> robot.tau_max
  static const QRegularExpression index(R"(\[\d+\]$)");
  QString base = errorField;
  base.remove(index);
  if (findField(base)) return base;
  // The Bullet plant names its own settings (core/sim/bullet_plant.hpp): the mismatch fields.
  static const QMap<QString, QString> bullet{
      {"bullet.payload", "plant.mismatch.payload"},
      {"bullet.crank_mass_error", "plant.mismatch.crank_mass_scale"},
      {"bullet.rod_mass_error", "plant.mismatch.rod_mass_scale"},
      {"bullet.rotor_inertia_error", "plant.mismatch.rotor_inertia_scale"},
      {"bullet.motor_viscous", "plant.mismatch.viscous_active"},
      {"bullet.motor_coulomb", "plant.mismatch.coulomb_active"},
      {"bullet.passive_viscous", "plant.mismatch.viscous_passive"},
      {"bullet.passive_coulomb", "plant.mismatch.coulomb_passive"}};
  if (bullet.contains(errorField)) return bullet.value(errorField);
  if (errorField.startsWith("scenario.")) return "scenario.builtin";
  if (errorField.startsWith("bullet.") || errorField.startsWith("plant.")) return "plant.type";
  if (errorField.startsWith("saturation.")) return "saturation.mode";
  if (errorField.startsWith("anti_windup.")) return "anti_windup.mode";
  if (errorField.startsWith("controller.")) return "controller.D";
  if (errorField.startsWith("governor.")) return "governor.enabled";
  return {};
}

QString plainLabel(const ParamField& f) {
  QString plain = f.label;
  static const QRegularExpression sub("<sub>(.*?)</sub>");
  plain.replace(sub, "_\\1");
  static const QRegularExpression tag("<[^>]*>");
  plain.remove(tag);
  return plain;
}

QStringList paramGroups() {
  return {"Controller", "Anti-windup", "Saturation", "Scenario", "Plant", kGovernorGroup};
}

QString friendlyError(const QString& message) {
  QString out = message;
  static const QRegularExpression path(
      R"(\b(controller|anti_windup|saturation|robot|scenario|plant|governor)(\.[A-Za-z0-9_]+)+(\[\d+\])?)");
  // Replace every dotted path that names a field with its plain label.
  QRegularExpressionMatchIterator it = path.globalMatch(message);
  QList<QPair<QString, QString>> repl;
  while (it.hasNext()) {
    const QString p = it.next().captured(0);
    if (const ParamField* f = findField(p)) repl.append({p, plainLabel(*f)});
  }
  for (const auto& [from, to] : repl) out.replace(from, to);
  return out;
}

}  // namespace fivebar::ui
