// Benchmarks of the parameter sweeps (fivebar-bench), issue #18.
//
// Sweep20x20: a 20 x 20 sweep of the paper scenario, AWCA, model plant, metrics only (no
// trace: RunOptions::keep_trace = false, no row sink), on all cores (runSweep's pool): the
// axes anti_windup.T2 = 1..6 ms (T2 < T1 = 7 ms) and controller.D = 0.5..1. 400 runs of about
// 5 150 samples each. With the harmonic-balance verdict of every point (what `fivebar sweep`
// writes); Sweep20x20/no_verdict without it, to show what the verdict costs.
// Goal (issue #18): <= 1 s wall on two cores.

#include <benchmark/benchmark.h>

#include "core/tune/sweep.hpp"

namespace {

void runSweep20x20(benchmark::State& state, bool verdict) {
  fivebar::tune::SweepSpec s;
  s.base.scenario.builtin = fivebar::ScenarioKind::Paper;
  s.axes = {fivebar::tune::parseSweepAxis("anti_windup.T2=0.001:0.006:20"),
            fivebar::tune::parseSweepAxis("controller.D=0.5:1:20")};
  s.modes = {fivebar::AwMode::Awca};
  s.plant = fivebar::PlantType::Model;
  s.verdict = verdict;
  long samples = 0;
  for (auto _ : state) {
    const fivebar::tune::SweepResult r = fivebar::tune::runSweep(s);
    samples = 0;
    for (const auto& row : r.rows) samples += row.result.samples;
    benchmark::DoNotOptimize(r.rows.data());
  }
  state.counters["runs"] = 400;
  state.counters["samples"] = static_cast<double>(samples);
}
void sweep20x20(benchmark::State& state) {
  runSweep20x20(state, true);
}
void sweep20x20NoVerdict(benchmark::State& state) {
  runSweep20x20(state, false);
}
BENCHMARK(sweep20x20)->Name("Sweep20x20")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(sweep20x20NoVerdict)
    ->Name("Sweep20x20/no_verdict")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
