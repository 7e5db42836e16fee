// MujocoStep/fivebar (fivebar-bench, built only when MuJoCo is found: libmujoco-dev).
//
// The reference of issue #18's goal "ClosedLoopStep/model >= 10x cheaper than MuJoCo's mj_step
// of the same five-bar measured in the same run": one mj_step of an MJCF model of the default
// five-bar, built at run time from ParamSet{} (the plant's robot, plantRobot(p)), so that it stays
// the same five-bar when the defaults change:
// - two cranks, hinge joints about z at the motor axes A_i, driven by motors (gear 1, torque
//   limit tau_max), the rotor inertia I_m as the joint's armature (it adds I_m to M_q's diagonal,
//   as eq. 5b does);
// - two rods, hinge joints at the elbows B_i;
// - the closed chain closed at the end effector E by an equality `connect` constraint between
//   the two rods (MuJoCo's constraint solver; the model plant solves the chain analytically);
// - every point mass of RobotParams (eq. 5b) as a small sphere of that mass where the model puts
//   it: crank masses at A_i + s (B_i - A_i) on the crank, rod masses at B_i + s (E - B_i) on the
//   rod, end-effector masses at E on rod 0 (radius 0.1 mm: its own inertia 2/5 m r^2 is about
//   1e-6 of the crank's);
// - RK4, timestep = controller.Ts / plant.substeps (one mj_step is one plant sub-step, as
//   ClosedLoopStep's plant integrates one RK4 step per sub-step), motion in the plane (hinges
//   about z, gravity = robot.gravity in the plane), no contacts; MuJoCo's default solver
//   (Newton, 100 iterations, tolerance 1e-8). The connect is made stiff: solref time constant
//   2 timesteps (MuJoCo's smallest advised), solimp 0.9999 (MuJoCo's largest impedance). With
//   MuJoCo's default softness (0.02 s, 0.9-0.95) the chain opened by 0.3 mm under these torques
//   and the accelerations were about 1 % off the model's (qacc_rel below, 0.8 % at 0.99-0.999);
//   stiff, the ends stay within 0.1 um and qacc_rel is about 1e-4, at the same cost (Newton
//   converges in one iteration on three equality rows).
// MujocoStep/fivebar_euler: the same with MuJoCo's default semi-implicit Euler, one forward pass
//   per step instead of RK4's four (context only: not the same integrator as the model plant).
// The model is assembled at the default scenario's start pose (q from the inverse kinematics),
// so qpos = 0 is that pose.
// One iteration: set ctrl to a torque of the controller's size (a joint-space PD around the start
// pose plus a 2 Hz sinusoid of 5 N m, clipped to tau_max: the state stays bounded however long
// the benchmark runs) and call mj_step once. Counters: nv (degrees of freedom before the
// constraint), nefc (constraint rows per step, 3 for the 3-D connect), solver_iter (mean
// iterations of the last RK4 stage's constraint solve), closure_um (the largest distance between
// the two rods' ends E over the run, micrometres, as mj_step's first forward pass computes them),
// qacc_rel (|qddot_MuJoCo - qddot_model| / |qddot_model| of the cranks at rest at the start pose
// under tau = (3, -2) N m, against FiveBar::forwardDynamics, eq. 5a: that it is the same five-bar).

#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>

#include "core/model/fivebar.hpp"
#include "core/params/param_set.hpp"

namespace {

using fivebar::Body;
using fivebar::Vec2;

constexpr double kSphereRadius = 1e-4;  // m

std::string xyz(const Vec2& v) {
  std::ostringstream o;
  o.precision(17);
  o << v.x() << ' ' << v.y() << " 0";
  return o.str();
}

std::string sphere(const std::string& name, const Vec2& pos, double m) {
  std::ostringstream o;
  o.precision(17);
  o << "<geom name=\"" << name << "\" type=\"sphere\" size=\"" << kSphereRadius << "\" pos=\""
    << xyz(pos) << "\" mass=\"" << m << "\" contype=\"0\" conaffinity=\"0\"/>";
  return o.str();
}

/// The MJCF of the five-bar of `p` (its plant robot) assembled at the scenario's start pose.
struct Mjcf {
  std::string xml;
  Vec2 q;  ///< the motor angles of the start pose (qpos = 0)
};
Mjcf fivebarMjcf(const fivebar::ParamSet& p, const char* integrator) {
  const fivebar::RobotParams r = fivebar::plantRobot(p);
  const fivebar::FiveBar model(r);
  const Vec2 E = p.scenario.start;
  const Vec2 q = model.inverse(E);
  const std::array<Vec2, 2> B = model.elbows(q);
  std::array<std::string, 2> crank_geoms, rod_geoms;
  for (const fivebar::PointMass& pm : r.masses) {
    if (pm.m <= 0) continue;
    const int i = pm.leg;
    switch (pm.body) {
      case Body::Crank:  // in the crank's frame (origin A_i)
        crank_geoms[i] += sphere(pm.name, pm.s * (B[i] - r.A[i]), pm.m);
        break;
      case Body::Rod:  // in the rod's frame (origin B_i)
        rod_geoms[i] += sphere(pm.name, pm.s * (E - B[i]), pm.m);
        break;
      case Body::EndEffector:  // at E, carried by rod 0
        rod_geoms[0] += sphere(pm.name, E - B[0], pm.m);
        break;
    }
  }
  const double timestep = p.controller.Ts / p.plant.substeps;
  std::ostringstream o;
  o.precision(17);
  o << "<mujoco model=\"fivebar\">\n"
    << "<compiler angle=\"radian\"/>\n"
    << "<option timestep=\"" << timestep << "\" integrator=\"" << integrator << "\" gravity=\""
    << xyz(r.gravity) << "\">\n"
    << "<flag contact=\"disable\"/>\n</option>\n<worldbody>\n";
  for (int i = 0; i < 2; ++i) {
    o << "<body name=\"crank" << i << "\" pos=\"" << xyz(r.A[i]) << "\">\n"
      << "<joint name=\"q" << i << "\" type=\"hinge\" axis=\"0 0 1\" armature=\"" << r.I_m
      << "\"/>\n"
      << crank_geoms[i] << "\n"
      << "<body name=\"rod" << i << "\" pos=\"" << xyz(B[i] - r.A[i]) << "\">\n"
      << "<joint name=\"theta" << i << "\" type=\"hinge\" axis=\"0 0 1\"/>\n"
      << rod_geoms[i] << "\n"
      << "<site name=\"E" << i << "\" pos=\"" << xyz(E - B[i]) << "\"/>\n"
      << "</body>\n</body>\n";
  }
  o << "</worldbody>\n<equality>\n<connect body1=\"rod0\" body2=\"rod1\" anchor=\"" << xyz(E - B[0])
    << "\" solref=\"" << 2 * timestep
    << " 1\" solimp=\"0.9999 0.9999 0.001\"/>\n</equality>\n<actuator>\n";
  for (int i = 0; i < 2; ++i)
    o << "<motor joint=\"q" << i << "\" gear=\"1\" ctrllimited=\"true\" ctrlrange=\""
      << -r.tau_max[i] << ' ' << r.tau_max[i] << "\"/>\n";
  o << "</actuator>\n</mujoco>\n";
  return {o.str(), q};
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

/// Compiles `xml` from memory (a one-file virtual file system).
std::unique_ptr<mjModel, ModelDeleter> loadMjcf(const std::string& xml, std::string& error) {
  auto vfs = std::make_unique<mjVFS>();  // about 2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  const char* name = "fivebar.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    error = "mj_makeEmptyFileVFS failed";
    return nullptr;
  }
  const int f = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[f], xml.data(), xml.size());
  char err[1000] = "";
  std::unique_ptr<mjModel, ModelDeleter> m(mj_loadXML(name, vfs.get(), err, sizeof err));
  mj_deleteVFS(vfs.get());
  if (!m) error = err;
  return m;
}

void mujocoStep(benchmark::State& state, const char* integrator) {
  const fivebar::ParamSet p;
  std::string error;
  const Mjcf mjcf = fivebarMjcf(p, integrator);
  const auto m = loadMjcf(mjcf.xml, error);
  if (!m) {
    state.SkipWithError(("MJCF: " + error).c_str());
    return;
  }
  const std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  const int e0 = mj_name2id(m.get(), mjOBJ_SITE, "E0");
  const int e1 = mj_name2id(m.get(), mjOBJ_SITE, "E1");
  const int q0 = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "q0")];
  const int q1 = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "q1")];
  const std::array<int, 2> qadr{q0, q1};
  const std::array<int, 2> vadr{m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, "q0")],
                                m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, "q1")]};
  // The same five-bar: at rest at the start pose, MuJoCo's crank accelerations under a torque
  // against the model's forward dynamics (eq. 5a), before the timed loop.
  const fivebar::FiveBar model(fivebar::plantRobot(p));
  fivebar::Kinematics k;
  model.kinematics(mjcf.q, k);
  const Vec2 tau(3.0, -2.0);
  const Vec2 qdd = model.forwardDynamics(k, Vec2::Zero(), tau);
  d->ctrl[0] = tau[0];
  d->ctrl[1] = tau[1];
  mj_forward(m.get(), d.get());
  const double qacc_rel =
      Vec2(d->qacc[vadr[0]] - qdd[0], d->qacc[vadr[1]] - qdd[1]).norm() / qdd.norm();
  mj_resetData(m.get(), d.get());
  // PD around qpos = 0 (the start pose): about 10 Hz for the crank's ~0.02 kg m^2, damping 0.7.
  constexpr double kp = 80, kd = 1.8, amplitude = 5.0, omega = 2 * std::numbers::pi * 2.0;
  double closure = 0, iterations = 0, nefc = 0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    for (int i = 0; i < 2; ++i) {
      const double u = amplitude * std::sin(omega * d->time + i * std::numbers::pi / 2) -
                       kp * d->qpos[qadr[i]] - kd * d->qvel[vadr[i]];
      d->ctrl[i] = std::clamp(u, -p.robot.tau_max[i], p.robot.tau_max[i]);
    }
    mj_step(m.get(), d.get());
    const mjtNum* a = d->site_xpos + 3 * e0;
    const mjtNum* b = d->site_xpos + 3 * e1;
    closure = std::max(closure, std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
    iterations += d->solver_iter;
    nefc += d->nefc;
    ++steps;
  }
  for (int i = 0; i < m->nq; ++i)
    if (!std::isfinite(d->qpos[i])) state.SkipWithError("MuJoCo's state is not finite");
  state.counters["nv"] = m->nv;
  state.counters["nefc"] = steps ? nefc / steps : 0;
  state.counters["solver_iter"] = steps ? iterations / steps : 0;
  state.counters["closure_um"] = closure * 1e6;
  state.counters["qacc_rel"] = qacc_rel;
}

void mujocoStepRk4(benchmark::State& state) {
  mujocoStep(state, "RK4");
}
void mujocoStepEuler(benchmark::State& state) {
  mujocoStep(state, "Euler");
}

}  // namespace

BENCHMARK(mujocoStepRk4)->Name("MujocoStep/fivebar");
BENCHMARK(mujocoStepEuler)->Name("MujocoStep/fivebar_euler");
