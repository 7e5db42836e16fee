// Benchmarks of the Bullet plant (fivebar-bench).
//
// PlantStep/bullet: one controller sample (Ts = 0.25 ms) of the Bullet plant as the engine builds
// it (makePlant: two Bullet steps per sample, ten Gauss-Seidel sweeps at most), kept moving by a
// joint PD law that tracks a 2 Hz sinusoid around a central pose, as PlantStep/model.
// ClosedLoopStep/bullet: one sample of the whole closed loop (reference, controller, eq. 9,
// anti-windup, Bullet plant over Ts) on the default scenario. Goal: <= 12 us (20x real time).

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/sim/bullet_plant.hpp"
#include "core/sim/plant_factory.hpp"
#include "core/sim/simulator.hpp"

namespace {

using fivebar::FiveBar;
using fivebar::Vec2;

constexpr double kTs = 0.25e-3;  // controller sample time (4 kHz)
constexpr int kRing = 4000;      // one second of samples: the reference period divides it

void plantStepBullet(benchmark::State& state) {
  const FiveBar robot;
  std::vector<Vec2> qref(kRing);
  for (int i = 0; i < kRing; ++i) {
    const double ph = 2 * std::numbers::pi * 2.0 * i * kTs;
    qref[i] = robot.inverse(Vec2(0.0, 0.32) + Vec2(0.08 * std::sin(ph), 0.05 * std::sin(2 * ph)));
  }
  fivebar::ParamSet p;
  auto plant = fivebar::makePlant(p, fivebar::PlantType::Bullet);
  auto* bp = dynamic_cast<fivebar::BulletPlant*>(plant.get());
  bp->setState(qref[0], Vec2(1.5, -1.0), Vec2(0.2, -0.1));
  const double Kp = 20.0, Kd = 0.8;  // N m/rad, N m s/rad: ~30 rad/s closed loop
  fivebar::PlantCommand cmd;
  int i = 0;
  for (auto _ : state) {
    const fivebar::PlantOutput& out = plant->output();
    cmd.tau = Kp * (qref[i] - out.q) - Kd * out.qd;
    plant->step(cmd, kTs);
    benchmark::DoNotOptimize(plant->output().x);
    if (++i == kRing) i = 0;
  }
  if (!plant->output().ok) state.SkipWithError(plant->output().error.c_str());
}

void closedLoopStepBullet(benchmark::State& state) {
  fivebar::ParamSet p;
  auto sim =
      std::make_unique<fivebar::Simulation>(p, fivebar::AwMode::Awca, fivebar::PlantType::Bullet);
  for (auto _ : state) {
    if (!sim->step()) {
      state.PauseTiming();
      sim = std::make_unique<fivebar::Simulation>(p, fivebar::AwMode::Awca,
                                                  fivebar::PlantType::Bullet);
      state.ResumeTiming();
    }
  }
}

}  // namespace

BENCHMARK(plantStepBullet)->Name("PlantStep/bullet");
BENCHMARK(closedLoopStepBullet)->Name("ClosedLoopStep/bullet");
