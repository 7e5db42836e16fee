// Validation of a parameter set: every field against its bound (ParamError names both).
#include <cmath>
#include <sstream>

#include "core/common/error.hpp"
#include "core/io/param_set.hpp"

namespace fivebar {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(8);
  s << v;
  return s.str();
}

void positive(const std::string& f, double v, const std::string& unit = "") {
  if (!(v > 0) || !std::isfinite(v)) throw ParamError(f, "> 0" + unit, num(v));
}
void nonneg(const std::string& f, double v, const std::string& unit = "") {
  if (!(v >= 0) || !std::isfinite(v)) throw ParamError(f, ">= 0" + unit, num(v));
}
void range(const std::string& f, double v, double lo, double hi, const std::string& unit = "") {
  if (!(v >= lo && v <= hi)) throw ParamError(f, "in [" + num(lo) + ", " + num(hi) + "]" + unit, num(v));
}
void oneOf(const std::string& f, const std::string& v, std::initializer_list<const char*> allowed) {
  std::string list;
  for (const char* a : allowed) {
    if (v == a) return;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  throw ParamError(f, "one of " + list, "\"" + v + "\"");
}

}  // namespace

void validate(const ParamSet& p) {
  const RobotParams& r = p.robot;
  for (int i = 0; i < 2; ++i) {
    std::string leg = "[";  // built by appends: GCC 12's -Wrestrict misfires on "[" + s (PR 105329)
    leg += std::to_string(i);
    leg += ']';
    if (!std::isfinite(r.A[i].sum())) throw ParamError("robot.A" + leg, "finite", "non-finite");
    range("robot.crank" + leg, r.crank[i], 1e-3, 10, " m");
    range("robot.rod" + leg, r.rod[i], 1e-3, 10, " m");
    if (r.working_mode[i] != 1 && r.working_mode[i] != -1)
      throw ParamError("robot.working_mode" + leg, "+1 or -1", std::to_string(r.working_mode[i]));
    positive("robot.tau_max" + leg, r.tau_max[i], " N m");
  }
  if (r.assembly_mode != 1 && r.assembly_mode != -1)
    throw ParamError("robot.assembly_mode", "+1 or -1", std::to_string(r.assembly_mode));
  if (r.masses.empty()) throw ParamError("robot.masses", "at least one point mass", "none");
  for (size_t i = 0; i < r.masses.size(); ++i) {
    const std::string f = "robot.masses[" + std::to_string(i) + "]";
    const PointMass& m = r.masses[i];
    nonneg(f + ".m", m.m, " kg");
    range(f + ".s", m.s, 0, 1);
    if (m.leg != 0 && m.leg != 1) throw ParamError(f + ".leg", "0 or 1", std::to_string(m.leg));
  }
  nonneg("robot.I_m", r.I_m, " kg m^2");
  if (!std::isfinite(r.gravity.sum())) throw ParamError("robot.gravity", "finite", "non-finite");
  range("robot.min_leg_sin", r.min_leg_sin, 0, 0.9);
  range("robot.min_rod_sin", r.min_rod_sin, 0, 0.9);

  const ControllerParams& c = p.controller;
  range("controller.D", c.D, 0.05, 10);
  range("controller.T_el", c.T_el, 1e-5, 1, " s");
  range("controller.Ts", c.Ts, 1e-6, 0.01, " s");
  if (c.Ts > c.T_el)
    throw ParamError("controller.Ts", "<= controller.T_el (" + num(c.T_el) + " s)", num(c.Ts),
                     "the inverter delay must be resolved by the sampling");
  oneOf("controller.discretization", c.discretization, {"tustin", "backward_euler"});

  const AntiWindupParams& a = p.anti_windup;
  oneOf("anti_windup.mode", a.mode, {"linear", "saturated", "awcs", "awca", "clamping", "backcalc", "vector"});
  positive("anti_windup.T1", a.T1, " s");
  positive("anti_windup.T2", a.T2, " s");
  if (!(a.T2 < a.T1))
    throw ParamError("anti_windup.T2", "< anti_windup.T1 (" + num(a.T1) + " s)", num(a.T2),
                     "eq. (14) needs 0 < T2 < T1");
  if (a.T1 > 10) throw ParamError("anti_windup.T1", "<= 10 s", num(a.T1));
  oneOf("anti_windup.gamma_rest", a.gamma_rest, {"zero", "last"});
  oneOf("anti_windup.k_select", a.k_select, {"overload", "dominant"});
  range("anti_windup.gamma_max", a.gamma_max, 1, 1e6);
  range("anti_windup.T_t", a.T_t, 1e-5, 10, " s");

  for (int i = 0; i < 2; ++i) range("saturation.u_max[" + std::to_string(i) + "]", p.saturation.u_max[i], 1e-3, 1e6, " m/s^2");
  oneOf("saturation.mode", p.saturation.mode, {"static", "torque"});

  const ScenarioParams& s = p.scenario;
  oneOf("scenario.builtin", s.builtin, {"paper", "mild", "severe", "custom"});
  range("scenario.speed_factor", s.speed_factor, 0.01, 100);
  if (s.builtin == "custom" && s.file.empty() && s.segments.empty())
    throw ParamError("scenario.segments", "at least one segment for a custom scenario", "none");

  const PlantParams& pl = p.plant;
  oneOf("plant.type", pl.type, {"ideal", "model", "bullet"});
  range("plant.T_el", pl.T_el, 1e-5, 1, " s");
  if (pl.substeps < 1 || pl.substeps > 1000)
    throw ParamError("plant.substeps", "in [1, 1000]", std::to_string(pl.substeps));
  const MismatchParams& m = pl.mismatch;
  range("plant.mismatch.payload", m.payload, 0, 100, " kg");
  range("plant.mismatch.crank_mass_scale", m.crank_mass_scale, 0.01, 10);
  range("plant.mismatch.rod_mass_scale", m.rod_mass_scale, 0.01, 10);
  range("plant.mismatch.rotor_inertia_scale", m.rotor_inertia_scale, 0.01, 10);
  range("plant.mismatch.viscous_active", m.viscous_active, 0, 100, " N m s/rad");
  range("plant.mismatch.coulomb_active", m.coulomb_active, 0, 100, " N m");
  range("plant.mismatch.viscous_passive", m.viscous_passive, 0, 100, " N m s/rad");
  range("plant.mismatch.coulomb_passive", m.coulomb_passive, 0, 100, " N m");

  range("simulation.diverge_error", p.simulation.diverge_error, 1e-4, 10, " m");
  range("simulation.settle_tolerance", p.simulation.settle_tolerance, 1e-7, 0.1, " m");
  range("simulation.t_end", p.simulation.t_end, 0, 3600, " s");
}

RobotParams plantRobot(const ParamSet& p) {
  RobotParams r = p.robot;
  const MismatchParams& m = p.plant.mismatch;
  for (PointMass& pm : r.masses) {
    if (pm.body == Body::Crank) pm.m *= m.crank_mass_scale;
    if (pm.body == Body::Rod) pm.m *= m.rod_mass_scale;
  }
  if (m.payload > 0) r.masses.push_back({"payload", Body::EndEffector, 0, 1.0, m.payload});
  r.I_m *= m.rotor_inertia_scale;
  return r;
}

}  // namespace fivebar
