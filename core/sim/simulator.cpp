#include "core/sim/simulator.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <thread>

#include "core/common/error.hpp"
#include "core/params/schema.hpp"
#include "core/sim/model_plant.hpp"
#include "core/sim/plant_factory.hpp"

namespace fivebar {

void checkSampleCount(double Ts, double t_end, bool t_end_from_scenario) {
  const double samples = t_end / Ts;
  if (samples <= kMaxRunSamples) return;
  const std::string endText =
      numberText(t_end) + " s" +
      (t_end_from_scenario ? " (simulation.t_end = 0: the scenario's)" : "");
  throw ParamError(
      "simulation.t_end",
      "simulation.t_end / controller.Ts <= " + numberText(kMaxRunSamples) +
          " samples (the run's sample-count limit)",
      endText + " / " + numberText(Ts) + " s = " + numberText(std::ceil(samples)) + " samples",
      "a shorter simulation.t_end or a longer controller.Ts");
}

Simulation::Simulation(const ParamSet& p, std::optional<AwMode> mode,
                       std::optional<PlantType> plant, bool check_scenario, RunOptions options)
    : p_(p), mode_(mode.value_or(p.anti_windup.mode)), options_(std::move(options)) {
  if (plant) p_.plant.type = *plant;
  p_.anti_windup.mode = mode_;
  validate(p_);
  traj_ = Trajectory::fromScenario(p_.scenario);
  Ts_ = p_.controller.Ts;
  tEnd_ = p_.simulation.t_end > 0 ? p_.simulation.t_end : traj_.duration();
  governedEnd_ = p_.governor.enabled && !(p_.simulation.t_end > 0);
  // A governed run on the scenario's timing lasts until its path time has run through, at most
  // the duration / sdot_min.
  checkSampleCount(Ts_, governedEnd_ ? tEnd_ / p_.governor.sdot_min : tEnd_,
                   !(p_.simulation.t_end > 0));
  if (check_scenario) traj_.check(FiveBar(p_.robot));
  ctrl_ = std::make_unique<Controller>(p_, mode_);
  plant_ = makePlant(p_, p_.plant.type);
  const Reference r0 = traj_.eval(0);
  plant_->reset(r0.x);
  // Decided once: the same geometry gives the controller the plant's kinematics every sample.
  sharedKin_ = plant_->takesTorque() ? plant_->kinematicsFor(ctrl_->model().params()) : nullptr;
  nEnd_ = static_cast<long>(std::floor(tEnd_ / Ts_ + 1e-9));
  nMax_ = governedEnd_ ? static_cast<long>(std::floor(tEnd_ / p_.governor.sdot_min / Ts_ + 1e-9))
                       : nEnd_;
  if (p_.governor.enabled)
    gov_ = std::make_unique<Governor>(p_.governor, traj_,
                                      Vec2(p_.saturation.u_max[0], p_.saturation.u_max[1]), Ts_);
  metrics_.emplace(traj_, p_.simulation.settle_tolerance);
  if (options_.keep_trace) trace_.rows.reserve(static_cast<size_t>(nEnd_) + 1);
}

Simulation::~Simulation() = default;

void Simulation::fail(const std::string& why) {
  diverged_ = true;
  done_ = true;
  tDiverged_ = time();
  std::ostringstream s;
  s.precision(4);
  s << "diverged at t = " << std::fixed << tDiverged_ << " s: " << why;
  reason_ = s.str();
}

bool Simulation::step() {
  if (done_) return false;
  const double t = time();
  const Reference ref = gov_ ? gov_->reference(t, cursor_) : traj_.eval(t, cursor_);
  const PlantOutput& po = plant_->output();
  if (!po.ok) {
    fail(po.error);
    return false;
  }
  // Built in place (ControllerOutput is large: no copy of it per sample).
  const ControllerOutput co = [&] {
    if (!plant_->takesTorque()) return ctrl_->stepCartesian(ref, po.x, po.xd, po.q, po.qd);
    if (sharedKin_)  // the plant's kinematics at q: identical, cheaper
      return ctrl_->step(ref, po.q, po.qd, *sharedKin_);
    return ctrl_->step(ref, po.q, po.qd);
  }();
  const double err = (po.x - ref.x).norm();
  const PathProjection pp = traj_.project(ref.part, po.x);
  if (options_.keep_trace || options_.row_sink) {
    // The row is built in place (in the trace when it is kept).
    Trace::Row scratch;
    Trace::Row& row = options_.keep_trace ? trace_.rows.emplace_back() : scratch;
    row[kT] = t;
    row[kXref] = ref.x.x();
    row[kYref] = ref.x.y();
    row[kVxRef] = ref.xd.x();
    row[kVyRef] = ref.xd.y();
    row[kAxRef] = ref.xdd.x();
    row[kAyRef] = ref.xdd.y();
    row[kX] = po.x.x();
    row[kY] = po.x.y();
    row[kVx] = po.xd.x();
    row[kVy] = po.xd.y();
    row[kUx] = co.u.x();
    row[kUy] = co.u.y();
    row[kVxSat] = co.v.x();
    row[kVySat] = co.v.y();
    row[kD] = pp.dist;
    row[kQ1] = po.q.x();
    row[kQ2] = po.q.y();
    row[kTau1] = co.tau.x();
    row[kTau2] = co.tau.y();
    row[kK] = co.k;
    row[kUmaxX] = co.u_max.x();
    row[kUmaxY] = co.u_max.y();
    row[kDLat] = pp.dist_extended;
    row[kGammaX] = co.gamma.x();
    row[kGammaY] = co.gamma.y();
    row[kLoopGap] = po.loop_gap;
    row[kSegment] = ref.segment;
    row[kPart] = ref.part;
    row[kSdot] = gov_ ? gov_->sdot() : 1.0;
    metrics_->add(row, pp);
    if (options_.row_sink) options_.row_sink(row);
  } else {
    // A metrics-only run writes no row: the accumulator gets what it reads (the same values).
    metrics_->add(MetricsAccumulator::Sample{.t = t,
                                             .part = ref.part,
                                             .segment = ref.segment,
                                             .x_ref = ref.x,
                                             .x = po.x,
                                             .xd = po.xd,
                                             .xd_ref = ref.xd,
                                             .u = co.u,
                                             .v = co.v,
                                             .u_max = co.u_max},
                  pp);
  }

  if (!co.ok || !std::isfinite(err)) {
    fail("the controller's output is not finite");
    return false;
  }
  if (err > p_.simulation.diverge_error) {
    std::ostringstream s;
    s << "position error " << err
      << " m exceeds simulation.diverge_error = " << p_.simulation.diverge_error << " m";
    fail(s.str());
    return false;
  }
  const RobotParams& rp = ctrl_->model().params();
  const SingularityMeasure& sm = co.kin.sing;
  if (sm.leg_sin[0] < rp.min_leg_sin || sm.leg_sin[1] < rp.min_leg_sin ||
      sm.rod_sin < rp.min_rod_sin) {
    std::ostringstream s;
    s << "the robot reached a singularity margin at E = (" << po.x.x() << ", " << po.x.y() << ") m";
    fail(s.str());
    return false;
  }
  plant_->step({co.v, co.tau}, Ts_);
  if (gov_) gov_->update(t, co.u, co.u_max, err);
  ++n_;
  // Governed: past the nominal end, the run goes on while the path time is behind it.
  if (n_ > nMax_ || (n_ > nEnd_ && !(governedEnd_ && gov_->lagging() &&
                                     gov_->tau(time()) <= tEnd_ + 1e-9 * Ts_))) {
    done_ = true;
    return false;
  }
  return true;
}

void Simulation::run(const std::function<bool()>& cancel) {
  long k = 0;
  while (step()) {
    if (cancel && (++k & 255) == 0 && cancel()) return;
  }
}

Metrics Simulation::metrics() const {
  Metrics m = metrics_->result();
  if (diverged_) {
    m.diverged = true;
    m.t_diverged = tDiverged_;
    m.reason = reason_;
  }
  return m;
}

RunResult simulate(const ParamSet& p, std::optional<AwMode> mode, std::optional<PlantType> plant,
                   bool check_scenario, const RunOptions& options) {
  Simulation sim(p, mode, plant, check_scenario, options);
  sim.run();
  return {sim.mode(), sim.params().plant.type, sim.takeTrace(), sim.metrics(), sim.samples()};
}

std::vector<RunResult> simulateModes(const ParamSet& p, const std::vector<AwMode>& modes,
                                     std::optional<PlantType> plant, int threads, bool keep_trace) {
  // Validate once up front so that errors surface on the caller's thread.
  { Simulation probe(p, modes.empty() ? std::optional<AwMode>{} : modes.front(), plant); }
  std::vector<RunResult> out(modes.size());
  const int n =
      threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::atomic<size_t> next{0};
  std::vector<std::string> errors(modes.size());
  const auto worker = [&] {
    for (size_t i; (i = next++) < modes.size();) {
      try {
        RunOptions o;
        o.keep_trace = keep_trace;
        out[i] = simulate(p, modes[i], plant, false, o);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(n, static_cast<int>(modes.size())); ++t)
    pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  for (size_t i = 0; i < modes.size(); ++i)
    if (!errors[i].empty()) throw Error("mode " + name(modes[i]) + ": " + errors[i]);
  return out;
}

}  // namespace fivebar
