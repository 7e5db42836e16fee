// Benchmarks of the model and the plants (fivebar-bench).
//
// PlantStep/*: one controller sample (Ts = 0.25 ms, default PlantSettings, all sub-steps) of a
// plant that is kept moving by a joint/Cartesian PD law tracking a 2 Hz sinusoid, so that every
// step sees a realistic moving state and a nonzero command. The PD law costs a few flops.
// Model/*: the per-configuration building blocks, over a ring of precomputed poses.

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/model/fivebar.hpp"
#include "core/sim/model_plant.hpp"

namespace {

using fivebar::FiveBar;
using fivebar::Kinematics;
using fivebar::Vec2;

constexpr double kTs = 0.25e-3;  // controller sample time (4 kHz)
constexpr int kRing = 4000;      // one second of samples: the reference period divides it

const Vec2 kCenter(0.0, 0.32);  // a central pose of the default workspace (m)

/// A 2 Hz reference around kCenter, in joint space (rad) or Cartesian space (m).
std::vector<Vec2> cartesianRing() {
  std::vector<Vec2> x(kRing);
  for (int i = 0; i < kRing; ++i) {
    const double ph = 2 * std::numbers::pi * 2.0 * i * kTs;
    x[i] = kCenter + Vec2(0.08 * std::sin(ph), 0.05 * std::sin(2 * ph));
  }
  return x;
}

std::vector<Vec2> jointRing(const FiveBar& robot) {
  std::vector<Vec2> q;
  q.reserve(kRing);
  for (const Vec2& x : cartesianRing()) q.push_back(robot.inverse(x));
  return q;
}

void plantStepModel(benchmark::State& state) {
  const FiveBar robot;
  const std::vector<Vec2> qref = jointRing(robot);
  fivebar::ModelPlant plant(robot, fivebar::PlantSettings{});
  plant.setState(qref[0], Vec2(1.5, -1.0), Vec2(0.2, -0.1));
  const double Kp = 20.0, Kd = 0.8;  // N m/rad, N m s/rad: ~30 rad/s closed loop
  fivebar::PlantCommand cmd;
  int i = 0;
  for (auto _ : state) {
    const fivebar::PlantOutput& out = plant.output();
    cmd.tau = Kp * (qref[i] - out.q) - Kd * out.qd;
    plant.step(cmd, kTs);
    benchmark::DoNotOptimize(plant.output().x);
    if (++i == kRing) i = 0;
  }
  if (!plant.output().ok) state.SkipWithError(plant.output().error.c_str());
}

void plantStepIdeal(benchmark::State& state) {
  const FiveBar robot;
  const std::vector<Vec2> xref = cartesianRing();
  fivebar::IdealPlant plant(robot, fivebar::PlantSettings{});
  plant.setState(xref[0], Vec2(0.3, -0.2));
  const double Kp = 900.0, Kd = 42.0;  // 1/s^2, 1/s: ~30 rad/s closed loop
  fivebar::PlantCommand cmd;
  int i = 0;
  for (auto _ : state) {
    const fivebar::PlantOutput& out = plant.output();
    cmd.u = Kp * (xref[i] - out.x) - Kd * out.xd;
    plant.step(cmd, kTs);
    benchmark::DoNotOptimize(plant.output().q);
    if (++i == kRing) i = 0;
  }
  if (!plant.output().ok) state.SkipWithError(plant.output().error.c_str());
}

void modelKinematics(benchmark::State& state) {
  const FiveBar robot;
  const std::vector<Vec2> q = jointRing(robot);
  Kinematics k;
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot.kinematics(q[i], k));
    benchmark::DoNotOptimize(k.J);
    if (++i == kRing) i = 0;
  }
}

std::vector<Kinematics> kinematicsRing(const FiveBar& robot) {
  std::vector<Kinematics> ks(kRing);
  const std::vector<Vec2> q = jointRing(robot);
  for (int i = 0; i < kRing; ++i) robot.kinematics(q[i], ks[i]);
  return ks;
}

void modelMassMatrix(benchmark::State& state) {
  const FiveBar robot;
  const std::vector<Kinematics> ks = kinematicsRing(robot);
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot.massMatrix(ks[i]));
    if (++i == kRing) i = 0;
  }
}

void modelForwardDynamics(benchmark::State& state) {
  fivebar::RobotParams p;
  p.gravity = Vec2(0.0, -9.81);  // exercise eta_q too
  const FiveBar robot(p);
  const std::vector<Kinematics> ks = kinematicsRing(robot);
  const Vec2 qd(2.0, -1.5), tau(0.3, -0.2);
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot.forwardDynamics(ks[i], qd, tau));
    if (++i == kRing) i = 0;
  }
}

}  // namespace

BENCHMARK(plantStepModel)->Name("PlantStep/model");
BENCHMARK(plantStepIdeal)->Name("PlantStep/ideal");
BENCHMARK(modelKinematics)->Name("Model/kinematics");
BENCHMARK(modelMassMatrix)->Name("Model/massMatrix");
BENCHMARK(modelForwardDynamics)->Name("Model/forwardDynamics");
