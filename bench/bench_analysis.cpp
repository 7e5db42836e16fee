// Benchmarks of the frequency-domain analysis (fivebar-bench).
//
// Analysis: the full analysis of the default parameter set as the studio runs it on a slider
// move: every mode (linear, saturated, awcs, awca, clamping, backcalc, vector), both views
// (velocity, full), continuous and sampled loci, harmonic balance with its intersections,
// norms (eq. 17, 21) and margins. Goal: <= 2 ms. T2 alternates over a few values so that
// nothing can be cached between iterations.
// Analysis/default: the default options (linear, awcs, awca; continuous only).

#include <benchmark/benchmark.h>

#include "core/analysis/analysis.hpp"

namespace {

void analysisFull(benchmark::State& state) {
  fivebar::ParamSet p;
  fivebar::analysis::AnalysisOptions o;
  o.modes = fivebar::allModes();
  o.sampled = true;
  const double T2s[] = {1.0e-3, 1.75e-3, 3.5e-3, 5.25e-3};
  int i = 0;
  size_t points = 0;
  for (auto _ : state) {
    p.anti_windup.T2 = T2s[i++ & 3];
    const fivebar::analysis::AnalysisResult r = fivebar::analysis::analyze(p, o);
    points = 0;
    for (const auto& l : r.loci) points += l.w.size();
    benchmark::DoNotOptimize(r.verdicts.data());
  }
  state.counters["locus_points"] = static_cast<double>(points);
}
BENCHMARK(analysisFull)->Name("Analysis")->Unit(benchmark::kMicrosecond);

void analysisDefault(benchmark::State& state) {
  const fivebar::ParamSet p;
  for (auto _ : state) {
    const fivebar::analysis::AnalysisResult r = fivebar::analysis::analyze(p);
    benchmark::DoNotOptimize(r.verdicts.data());
  }
}
BENCHMARK(analysisDefault)->Name("Analysis/default")->Unit(benchmark::kMicrosecond);

}  // namespace
