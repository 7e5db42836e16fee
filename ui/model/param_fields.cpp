#include "ui/model/param_fields.h"

#include <QMap>
#include <QRegularExpression>

namespace fivebar::ui {
namespace {

ParamField number(QString key, QString group, QString label, QString unit, double scale,
                  double sliderMin, double sliderMax, double spinMin, double spinMax, bool log,
                  int decimals, QString tooltip, std::function<double(const ParamSet&)> get,
                  std::function<void(ParamSet&, double)> set) {
  ParamField f;
  f.kind = FieldKind::Number;
  f.key = std::move(key);
  f.group = std::move(group);
  f.label = std::move(label);
  f.unit = std::move(unit);
  f.scale = scale;
  f.sliderMin = sliderMin;
  f.sliderMax = sliderMax;
  f.spinMin = spinMin;
  f.spinMax = spinMax;
  f.logScale = log;
  f.decimals = decimals;
  f.tooltip = std::move(tooltip);
  f.get = std::move(get);
  f.set = std::move(set);
  return f;
}

ParamField choice(QString key, QString group, QString label, QStringList values, QStringList labels,
                  QString tooltip, std::function<QString(const ParamSet&)> get,
                  std::function<void(ParamSet&, const QString&)> set) {
  ParamField f;
  f.kind = FieldKind::Choice;
  f.key = std::move(key);
  f.group = std::move(group);
  f.label = std::move(label);
  f.choices = std::move(values);
  f.choiceLabels = std::move(labels);
  f.tooltip = std::move(tooltip);
  f.getChoice = std::move(get);
  f.setChoice = std::move(set);
  return f;
}

ParamField flag(QString key, QString group, QString label, QString tooltip,
                std::function<bool(const ParamSet&)> get, std::function<void(ParamSet&, bool)> set) {
  ParamField f;
  f.kind = FieldKind::Flag;
  f.key = std::move(key);
  f.group = std::move(group);
  f.label = std::move(label);
  f.tooltip = std::move(tooltip);
  f.getFlag = std::move(get);
  f.setFlag = std::move(set);
  return f;
}

QString q(const std::string& s) { return QString::fromStdString(s); }

std::vector<ParamField> build() {
  std::vector<ParamField> v;
  const QString C = "Controller", A = "Anti-windup", S = "Saturation", Sc = "Scenario", P = "Plant";

  // ---- Controller (eq. 10-12) ----
  v.push_back(number("controller.D", C, "D", "", 1, 0.2, 3, 0.05, 10, false, 3,
                     "D: damping of the cascade, eq. (12): V1, T_I, V2, T_R, T_L follow from D and "
                     "T_el",
                     [](const ParamSet& p) { return p.controller.D; },
                     [](ParamSet& p, double x) { p.controller.D = x; }));
  v.push_back(number("controller.T_el", C, "T<sub>el</sub>", "ms", 1e3, 0.1, 20, 0.01, 1000, true, 3,
                     "T_el: inverter delay assumed by the design, eq. (10); the cascade is tuned "
                     "from it by eq. (12)",
                     [](const ParamSet& p) { return p.controller.T_el; },
                     [](ParamSet& p, double x) { p.controller.T_el = x; }));
  v.push_back(number("controller.Ts", C, "T<sub>s</sub>", "ms", 1e3, 0.02, 2, 0.001, 10, true, 3,
                     "Ts: controller sample time; the discrete controllers of eq. (11) and the "
                     "anti-windup filters run at 1/Ts (must be <= T_el)",
                     [](const ParamSet& p) { return p.controller.Ts; },
                     [](ParamSet& p, double x) { p.controller.Ts = x; }));

  // ---- Anti-windup (eq. 13-25) ----
  QStringList modes, modeLabels;
  for (const auto& m : allModes()) {
    modes << q(m);
    modeLabels << q(m);
  }
  v.push_back(choice("anti_windup.mode", A, "Focus mode", modes, modeLabels,
                     "The mode whose mechanism is drawn and whose saturation and harmonic-balance "
                     "verdict the status bar shows: awcs eq. (13)-(14), awca eq. (18)-(19), (25)",
                     [](const ParamSet& p) { return q(p.anti_windup.mode); },
                     [](ParamSet& p, const QString& s) { p.anti_windup.mode = s.toStdString(); }));
  v.push_back(number("anti_windup.T1", A, "T<sub>1</sub>", "ms", 1e3, 0.5, 100, 0.001, 10000, true, 3,
                     "T1: anti-windup design, eq. (14): P = (T2 s + 1)/(T1 s), and the bound "
                     "||H_delta||_1 = T1 of eq. (17); needs 0 < T2 < T1",
                     [](const ParamSet& p) { return p.anti_windup.T1; },
                     [](ParamSet& p, double x) { p.anti_windup.T1 = x; }));
  v.push_back(number("anti_windup.T2", A, "T<sub>2</sub>", "ms", 1e3, 0.1, 50, 0.001, 10000, true, 3,
                     "T2: anti-windup design, eq. (14): H_delta = T1/((T_el s + 1)(T2 s + 1)); "
                     "needs 0 < T2 < T1",
                     [](const ParamSet& p) { return p.anti_windup.T2; },
                     [](ParamSet& p, double x) { p.anti_windup.T2 = x; }));
  v.push_back(choice("anti_windup.gamma_rest", A, "γ at rest", {"zero", "last"},
                     {"zero (paper)", "last direction"},
                     "gamma_rest: the coupling gamma(i,j) of eq. (18) while the reference rests: "
                     "zero (footnote to eq. 18) or the last direction of motion",
                     [](const ParamSet& p) { return q(p.anti_windup.gamma_rest); },
                     [](ParamSet& p, const QString& s) { p.anti_windup.gamma_rest = s.toStdString(); }));
  v.push_back(choice("anti_windup.k_select", A, "Axis k", {"overload", "dominant"},
                     {"largest overload", "dominant motion"},
                     "k_select: the saturated axis k of eq. (19), (25) when both axes saturate: "
                     "largest |u_i|/u_max,i or largest |xdot_ref,i|",
                     [](const ParamSet& p) { return q(p.anti_windup.k_select); },
                     [](ParamSet& p, const QString& s) { p.anti_windup.k_select = s.toStdString(); }));
  v.push_back(number("anti_windup.gamma_max", A, "γ<sub>max</sub>", "", 1, 1, 1000, 1, 1e6, true, 2,
                     "gamma_max: |gamma(i,k)| of eq. (18) is clipped to this (gamma grows without "
                     "bound as xdot_k,ref -> 0); enters the bound of eq. (21)",
                     [](const ParamSet& p) { return p.anti_windup.gamma_max; },
                     [](ParamSet& p, double x) { p.anti_windup.gamma_max = x; }));
  v.push_back(number("anti_windup.T_t", A, "T<sub>t</sub>", "ms", 1e3, 0.5, 100, 0.01, 10000, true, 3,
                     "T_t: tracking time constant of back-calculation (modes backcalc and vector), "
                     "the classical alternative to eq. (13)",
                     [](const ParamSet& p) { return p.anti_windup.T_t; },
                     [](ParamSet& p, double x) { p.anti_windup.T_t = x; }));

  // ---- Saturation (eq. 15, 24) ----
  v.push_back(number("saturation.u_max[0]", S, "u<sub>max,x</sub>", "m/s²", 1, 1, 100, 0.001, 1e6, false, 2,
                     "u_max,x: saturation bound of the x axis in the linear framework, eq. (15) "
                     "(the paper: 25 m/s^2)",
                     [](const ParamSet& p) { return p.saturation.u_max[0]; },
                     [](ParamSet& p, double x) { p.saturation.u_max[0] = x; }));
  v.push_back(number("saturation.u_max[1]", S, "u<sub>max,y</sub>", "m/s²", 1, 1, 100, 0.001, 1e6, false, 2,
                     "u_max,y: saturation bound of the y axis in the linear framework, eq. (15)",
                     [](const ParamSet& p) { return p.saturation.u_max[1]; },
                     [](ParamSet& p, double x) { p.saturation.u_max[1] = x; }));
  v.push_back(number("robot.tau_max", S, "τ<sub>max</sub>", "N m", 1, 1, 60, 0.01, 1e6, false, 2,
                     "tau_max: torque limit of both motors; the inverters clip at it and eq. (24) "
                     "derives u_max from it in torque mode",
                     [](const ParamSet& p) { return p.robot.tau_max[0]; },
                     [](ParamSet& p, double x) { p.robot.tau_max = {x, x}; }));
  v.push_back(flag("saturation.mode", S, "Torque bound, eq. (24)",
                   "saturation.mode = torque: u_max from tau_max at the current state by eq. (24), "
                   "u_max = M_x^-1 (G tau_max - C_x xdot - eta_x); u_max then only sets the shape",
                   [](const ParamSet& p) { return p.saturation.mode == "torque"; },
                   [](ParamSet& p, bool on) { p.saturation.mode = on ? "torque" : "static"; }));

  // ---- Scenario ----
  v.push_back(choice("scenario.builtin", Sc, "Trajectory", {"paper", "mild", "severe", "custom"},
                     {"paper's experiment", "mild (no saturation)", "severe overload", "custom segments"},
                     "The reference trajectory {x_ref, xdot_ref, xddot_ref} (section IV-B): the "
                     "paper's two-part experiment (Fig. 8, 9), a mild or a severe overload of part 2, "
                     "or a scenario file",
                     [](const ParamSet& p) { return q(p.scenario.builtin); },
                     [](ParamSet& p, const QString& s) {
                       p.scenario.builtin = s.toStdString();
                       p.scenario.file.clear();
                     }));
  v.push_back(number("scenario.speed_factor", Sc, "Speed factor", "×", 1, 0.1, 10, 0.01, 100, true, 3,
                     "speed_factor: multiplies every motion's peak acceleration, i.e. the overload "
                     "of the saturation; durations scale by 1/sqrt(factor)",
                     [](const ParamSet& p) { return p.scenario.speed_factor; },
                     [](ParamSet& p, double x) { p.scenario.speed_factor = x; }));

  // ---- Plant ----
  v.push_back(choice("plant.type", P, "Plant", {"ideal", "model", "bullet"},
                     {"ideal (eq. 10)", "model (eq. 5a)", "Bullet multibody"},
                     "ideal: the linearized double integrators with inverter lag of eq. (10); model: "
                     "the nonlinear robot of eq. (5a); bullet: a Bullet multibody with friction",
                     [](const ParamSet& p) { return q(p.plant.type); },
                     [](ParamSet& p, const QString& s) { p.plant.type = s.toStdString(); }));
  v.push_back(number("plant.T_el", P, "T<sub>el</sub> (real)", "ms", 1e3, 0.1, 20, 0.01, 1000, true, 3,
                     "The drives' real inverter delay, eq. (10) (the design assumes controller.T_el)",
                     [](const ParamSet& p) { return p.plant.T_el; },
                     [](ParamSet& p, double x) { p.plant.T_el = x; }));
  v.push_back(number("plant.mismatch.payload", P, "Payload", "kg", 1, 0, 2, 0, 100, false, 3,
                     "Extra point mass at the end effector E; the controller keeps the nominal M_x "
                     "of eq. (9)",
                     [](const ParamSet& p) { return p.plant.mismatch.payload; },
                     [](ParamSet& p, double x) { p.plant.mismatch.payload = x; }));
  v.push_back(number("plant.mismatch.crank_mass_scale", P, "Crank masses", "×", 1, 0.25, 3, 0, 10, false, 3,
                     "Factor on the crank point masses of eq. (5b) (the controller keeps the nominal "
                     "model)",
                     [](const ParamSet& p) { return p.plant.mismatch.crank_mass_scale; },
                     [](ParamSet& p, double x) { p.plant.mismatch.crank_mass_scale = x; }));
  v.push_back(number("plant.mismatch.rod_mass_scale", P, "Rod masses", "×", 1, 0.25, 3, 0, 10, false, 3,
                     "Factor on the rod point masses of eq. (5b)",
                     [](const ParamSet& p) { return p.plant.mismatch.rod_mass_scale; },
                     [](ParamSet& p, double x) { p.plant.mismatch.rod_mass_scale = x; }));
  v.push_back(number("plant.mismatch.rotor_inertia_scale", P, "Rotor inertia", "×", 1, 0.25, 3, 0, 10, false, 3,
                     "Factor on the rotor inertia I_m of eq. (5b)",
                     [](const ParamSet& p) { return p.plant.mismatch.rotor_inertia_scale; },
                     [](ParamSet& p, double x) { p.plant.mismatch.rotor_inertia_scale = x; }));
  v.push_back(number("plant.mismatch.viscous_active", P, "Motor viscous", "N m s/rad", 1, 0, 0.2, 0, 100, false, 4,
                     "Viscous friction of each motor joint (Bullet plant only), unmodelled in eq. (5a)",
                     [](const ParamSet& p) { return p.plant.mismatch.viscous_active; },
                     [](ParamSet& p, double x) { p.plant.mismatch.viscous_active = x; }));
  v.push_back(number("plant.mismatch.coulomb_active", P, "Motor Coulomb", "N m", 1, 0, 2, 0, 100, false, 3,
                     "Coulomb friction of each motor joint (Bullet plant only)",
                     [](const ParamSet& p) { return p.plant.mismatch.coulomb_active; },
                     [](ParamSet& p, double x) { p.plant.mismatch.coulomb_active = x; }));
  v.push_back(number("plant.mismatch.viscous_passive", P, "Elbow viscous", "N m s/rad", 1, 0, 0.2, 0, 100, false, 4,
                     "Viscous friction of each passive elbow (Bullet plant only)",
                     [](const ParamSet& p) { return p.plant.mismatch.viscous_passive; },
                     [](ParamSet& p, double x) { p.plant.mismatch.viscous_passive = x; }));
  v.push_back(number("plant.mismatch.coulomb_passive", P, "Elbow Coulomb", "N m", 1, 0, 2, 0, 100, false, 3,
                     "Coulomb friction of each passive elbow (Bullet plant only)",
                     [](const ParamSet& p) { return p.plant.mismatch.coulomb_passive; },
                     [](ParamSet& p, double x) { p.plant.mismatch.coulomb_passive = x; }));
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
  static const QMap<QString, QString> bullet{{"bullet.payload", "plant.mismatch.payload"},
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

QStringList paramGroups() { return {"Controller", "Anti-windup", "Saturation", "Scenario", "Plant"}; }

QString friendlyError(const QString& message) {
  QString out = message;
  static const QRegularExpression path(R"(\b(controller|anti_windup|saturation|robot|scenario|plant)(\.[A-Za-z0-9_]+)+(\[\d+\])?)");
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
