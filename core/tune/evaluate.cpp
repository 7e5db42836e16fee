// evaluateSet: one set, one mode, as `fivebar run --metrics` runs it (core/tune/sweep.hpp), with
// the harmonic-balance verdict of the point and, on request, the overload bisection.
#include <algorithm>
#include <cmath>

#include "core/analysis/analysis.hpp"
#include "core/sim/simulator.hpp"
#include "core/tune/sweep.hpp"

namespace fivebar::tune {

namespace {

// The verdict comes from the "full" view (the loop around the saturation with the position
// loop K_pos closed as well, the loop the runs have), continuous. Checked against the runs
// (docs/tuning.md, "Which verdict"): on `severe` with AWCA and T1 = 100 ms the runs diverge for
// T2 <= 10 ms (between 10 and 15 ms), and neither view predicts a limit cycle anywhere in
// T2 = 5..60 ms: for eq. (14) the "velocity" locus stays right of Re = -1 (min Re = -(1 - T2/T1),
// the design note's argument), and the full one passes the -1/N ray without touching it. The
// divergence there is the robot running into a singularity margin after a 0.1 m overshoot, a
// large-signal effect of the path, which a describing function of the saturation alone does not
// see. What both views do show is the distance to a limit cycle (margin) shrinking with T2
// (full: 0.04 at 5 ms, 0.09 at 12 ms, 0.18 at 25 ms); the full view's is the smaller, the
// conservative one, and it is the loop that runs, so it is kept. The sampled loci move these
// by about 5 % at Ts = 0.25 ms and cost the discretization of every filter: not used.
LimitCycleVerdict verdictOf(const ParamSet& p, AwMode mode) {
  analysis::AnalysisOptions ao;
  ao.modes = {mode};
  const analysis::AnalysisResult r = analysis::analyze(p, ao);
  LimitCycleVerdict v;
  for (const analysis::Verdict& vd : r.verdicts) {
    if (vd.view != "full" || vd.sampled) continue;
    v.applicable = vd.applicable;
    v.limit_cycle = vd.limit_cycle;
    v.margin = vd.margin;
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
  Metrics m = sim.metrics();
  return m;
}

bool divergesAt(const ParamSet& p, const EvalOptions& o, double factor) {
  ParamSet q = p;
  q.scenario.speed_factor = factor;
  return runOnce(q, o, nullptr).diverged;
}

bool cancelled(const EvalOptions& o) {
  return o.cancel && o.cancel();
}

// The overload map (issue #18, deliverable 3): the largest scenario.speed_factor in [lo, hi]
// whose run does not diverge, by bisection on the geometric mean (the tolerance is relative).
//
// Assumption: divergence is monotone in the speed factor (a set that survives factor s survives
// every smaller one): a faster motion drives the saturation deeper, the describing-function
// picture of a region of attraction bounded by the unstable limit cycle's u^. When it fails (an
// island of divergence below a surviving factor, or survival above a divergent one), the
// bisection still returns a factor whose run was seen to survive, with a divergent one at most
// rel_tol above it: a boundary of the survival set, not necessarily its largest element. It is
// never a factor that was not run. Results: hi when hi survives; 0 when even lo diverges (no
// factor of the range survives).
double maxOverload(const ParamSet& p, const EvalOptions& o) {
  const OverloadSearch& s = o.overload;
  if (!divergesAt(p, o, s.hi)) return s.hi;
  if (cancelled(o) || divergesAt(p, o, s.lo)) return 0;
  double good = s.lo, bad = s.hi;  // good survives, bad diverges
  while (bad - good > s.rel_tol * good) {
    if (cancelled(o)) break;
    const double mid = std::sqrt(good * bad);
    if (mid <= good || mid >= bad) break;  // no double strictly between: as close as it gets
    (divergesAt(p, o, mid) ? bad : good) = mid;
  }
  return good;
}

}  // namespace

PointResult evaluateSet(const ParamSet& p, const EvalOptions& o) {
  PointResult r;
  r.metrics = runOnce(p, o, &r.samples);
  if (o.verdict && !cancelled(o)) r.verdict = verdictOf(p, o.mode.value_or(p.anti_windup.mode));
  if (o.metric == SweepMetric::MaxOverload && !cancelled(o)) r.max_overload = maxOverload(p, o);
  return r;
}

}  // namespace fivebar::tune
