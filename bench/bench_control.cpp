// Benchmarks of the closed loop (fivebar-bench).
//
// ClosedLoopStep/model, ClosedLoopStep/ideal: one controller sample in steady operation, i.e.
// one Simulation::step() of the default parameter set (awca on the paper scenario): reference,
// controller (position loop, velocity loop with anti-windup and the exact algebraic loop), the
// linearization of eq. (9), the plant over Ts, the trace row. When the run ends the Simulation is
// rebuilt with the timer paused, so only samples are timed. The trace is kept (Simulation(p)'s
// default), as the studio runs.
// ClosedLoopStep/model_notrace: the same sample of a metrics-only run (keep_trace = false, no
// row sink), as sweeps and `fivebar run --metrics` run.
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

void closedLoopStep(benchmark::State& state, fivebar::PlantType plant, bool keep_trace = true) {
  ParamSet p;
  p.plant.type = plant;
  fivebar::RunOptions options;
  options.keep_trace = keep_trace;
  std::optional<Simulation> sim;
  const auto build = [&] {
    if (keep_trace)
      sim.emplace(p);  // the interface of the benchmark: Simulation(p), trace kept
    else
      sim.emplace(p, std::nullopt, std::nullopt, true, options);
  };
  build();
  for (auto _ : state) {
    if (!sim->step()) {
      state.PauseTiming();
      if (sim->diverged()) state.SkipWithError(sim->divergeReason().c_str());
      build();
      state.ResumeTiming();
    }
  }
  if (keep_trace)
    benchmark::DoNotOptimize(sim->trace().rows.back());
  else
    benchmark::DoNotOptimize(sim->metrics().d_max);
}

void closedLoopStepModel(benchmark::State& state) {
  closedLoopStep(state, fivebar::PlantType::Model);
}
void closedLoopStepModelNoTrace(benchmark::State& state) {
  closedLoopStep(state, fivebar::PlantType::Model, false);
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
BENCHMARK(closedLoopStepModelNoTrace)->Name("ClosedLoopStep/model_notrace");
BENCHMARK(closedLoopStepIdeal)->Name("ClosedLoopStep/ideal");
BENCHMARK(compare4Modes)->Name("Compare4Modes")->Unit(benchmark::kMillisecond)->UseRealTime();
