// Benchmarks of the closed loop (fivebar-bench).
//
// ClosedLoopStep/model, ClosedLoopStep/ideal: one controller sample in steady operation, i.e.
// one Simulation::step() of the default parameter set (awca on the paper scenario): reference,
// controller (position loop, velocity loop with anti-windup and the exact algebraic loop), the
// linearization of eq. (9), the plant over Ts, the trace row. When the run ends the Simulation is
// rebuilt with the timer paused, so only samples are timed.
// Compare4Modes: linear, saturated, awcs and awca on the default scenario and plant (model),
// whole runs including set-up and metrics, through simulateModes on two threads (both cores).

#include <benchmark/benchmark.h>

#include <optional>
#include <vector>

#include "core/params/param_set.hpp"
#include "core/sim/simulator.hpp"

namespace {

using fivebar::ParamSet;
using fivebar::Simulation;

void closedLoopStep(benchmark::State& state, fivebar::PlantType plant) {
  ParamSet p;
  p.plant.type = plant;
  std::optional<Simulation> sim;
  sim.emplace(p);
  for (auto _ : state) {
    if (!sim->step()) {
      state.PauseTiming();
      if (sim->diverged()) state.SkipWithError(sim->divergeReason().c_str());
      sim.emplace(p);
      state.ResumeTiming();
    }
  }
  benchmark::DoNotOptimize(sim->trace().rows.back());
}

void closedLoopStepModel(benchmark::State& state) {
  closedLoopStep(state, fivebar::PlantType::Model);
}
void closedLoopStepIdeal(benchmark::State& state) {
  closedLoopStep(state, fivebar::PlantType::Ideal);
}

void compare4Modes(benchmark::State& state) {
  const ParamSet p;
  const std::vector<fivebar::AwMode> modes{fivebar::AwMode::Linear, fivebar::AwMode::Saturated,
                                           fivebar::AwMode::Awcs, fivebar::AwMode::Awca};
  for (auto _ : state) {
    const auto runs = fivebar::simulateModes(p, modes, {}, 2);
    benchmark::DoNotOptimize(runs.data());
  }
}

}  // namespace

BENCHMARK(closedLoopStepModel)->Name("ClosedLoopStep/model");
BENCHMARK(closedLoopStepIdeal)->Name("ClosedLoopStep/ideal");
BENCHMARK(compare4Modes)->Name("Compare4Modes")->Unit(benchmark::kMillisecond)->UseRealTime();
