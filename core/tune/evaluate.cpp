// evaluateSet: one set, one mode, as `fivebar run --metrics` runs it (core/tune/sweep.hpp).
#include <algorithm>

#include "core/analysis/analysis.hpp"
#include "core/sim/simulator.hpp"
#include "core/tune/sweep.hpp"

namespace fivebar::tune {

namespace {

LimitCycleVerdict verdictOf(const ParamSet& p, AwMode mode) {
  analysis::AnalysisOptions ao;
  ao.modes = {mode};
  const analysis::AnalysisResult r = analysis::analyze(p, ao);
  LimitCycleVerdict v;
  for (const analysis::Verdict& vd : r.verdicts) {
    if (vd.view != "full" || vd.sampled) continue;
    v.applicable = vd.applicable;
    v.limit_cycle = vd.limit_cycle;
    // The limit cycle that bounds the region of attraction: the unstable one of smallest u^
    // (else the smallest stable one).
    const analysis::Intersection* best = nullptr;
    for (const analysis::Intersection& x : vd.intersections) {
      const bool better = !best || (!x.stable && best->stable) ||
                          (x.stable == best->stable && x.uhat_rel < best->uhat_rel);
      if (better) best = &x;
    }
    if (best) {
      v.w = best->w;
      v.uhat_rel = best->uhat_rel;
    }
  }
  return v;
}

Metrics runOnce(const ParamSet& p, const EvalOptions& o, long* samples) {
  RunOptions ro;
  ro.keep_trace = false;
  Simulation sim(p, o.mode, o.plant, true, ro);
  sim.run(o.cancel);
  if (samples) *samples = sim.samples();
  return sim.metrics();
}

}  // namespace

PointResult evaluateSet(const ParamSet& p, const EvalOptions& o) {
  PointResult r;
  r.metrics = runOnce(p, o, &r.samples);
  if (o.verdict) r.verdict = verdictOf(p, o.mode.value_or(p.anti_windup.mode));
  return r;
}

}  // namespace fivebar::tune
