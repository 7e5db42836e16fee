#include "app/controller/control_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/params/param_json.hpp"
#include "core/sim/trace.hpp"

namespace fivebar::controller {

namespace {

std::int64_t clockNs(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::int64_t nowNs() {
  return clockNs(CLOCK_MONOTONIC);
}

timespec toTimespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(ns % 1000000000LL);
  return ts;
}

using link::ControllerState;
using link::MessageType;
using link::StateReason;

}  // namespace

ControlLoop::ControlLoop(std::unique_ptr<RobotIo> io, double Ts, ActiveSet* initial)
    : io_(std::move(io)),
      Ts_(Ts),
      robotKind_(io_->kind()),
      set_(initial),
      rows_(static_cast<std::size_t>(std::ceil(2.0 / Ts))) {
  published_.store(initial, std::memory_order_release);
  initial->appliedCycle.store(0, std::memory_order_release);
  const Reference r0 = initial->trajectory.eval(0);
  io_->placeAt(r0.x);
  io_->read(q_, qd_);
  initial->controller->model().tryForward(q_, x_);
  hold_ = x_;
  periods_.reserve(static_cast<std::size_t>(std::ceil(60.0 / Ts)));
}

ControlLoop::~ControlLoop() {
  stop();
  // The loop is gone: what it still owned, and what the preparation thread handed over.
  delete plan_;
  plan_ = nullptr;
  PreparedRun* r = nullptr;
  while (prepared_.pop(r)) delete r;
  while (retired_.pop(r)) delete r;
  PrepareRequest q;
  while (prepareRequests_.pop(q)) q.set->preparing.fetch_sub(1, std::memory_order_acq_rel);
}

std::string ControlLoop::start(int priority) {
  std::string log;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    log += "mlockall not permitted (" + std::string(std::strerror(errno)) + "); ";
  preparer_ = std::thread([this] { prepareLoop(); });
  thread_ = std::thread([this] { run(); });
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &sp);
  if (rc == 0) {
    log += "real-time loop on SCHED_FIFO priority " + std::to_string(priority);
  } else {
    log += "SCHED_FIFO not permitted (" + std::string(std::strerror(rc)) +
           "); real-time loop runs on SCHED_OTHER";
  }
  return log;
}

bool ControlLoop::stop(std::chrono::milliseconds wait) {
  quit_.store(true);
  if (thread_.joinable()) thread_.join();
  prepareQuit_.store(true, std::memory_order_release);
  wakePreparer();
  if (!preparer_.joinable()) return true;
  const auto until = std::chrono::steady_clock::now() + wait;
  while (!prepareDone_.load(std::memory_order_acquire)) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  preparer_.join();
  return true;
}

void ControlLoop::wakePreparer() {
  prepareWake_.fetch_add(1, std::memory_order_release);
  prepareWake_.notify_one();
}

PreparedRun* ControlLoop::prepare(const ActiveSet& set, std::uint64_t ticket,
                                  const Vec2& from) const {
  const auto t0 = std::chrono::steady_clock::now();
  auto r = std::make_unique<PreparedRun>();
  r->ticket = ticket;
  try {
    const ParamSet& p = set.params;
    r->trajectory = Trajectory::fromScenario(p.scenario, from);
    r->governor = std::make_unique<Governor>(
        p.governor, r->trajectory, Vec2(p.saturation.u_max[0], p.saturation.u_max[1]), Ts_);
  } catch (const std::exception& e) {
    r->governor.reset();
    r->error = e.what();
  }
  r->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r.release();
}

void ControlLoop::prepareLoop() {
  // Not real-time: builds what START asked for, frees what the loop is done with. Never blocks
  // the loop: everything passes through SPSC rings, and this thread sleeps on prepareWake_.
  while (true) {
    const std::uint32_t seen = prepareWake_.load(std::memory_order_acquire);
    PreparedRun* old = nullptr;
    while (retired_.pop(old)) delete old;
    PrepareRequest q;
    while (prepareRequests_.pop(q)) {
      // A request the loop has cancelled since (STOP, DISARM, link loss, fault) is skipped; one
      // cancelled while it is being built is dropped by the loop at the hand-over.
      PreparedRun* r = nullptr;
      if (q.ticket == wantedTicket_.load(std::memory_order_acquire) &&
          !prepareQuit_.load(std::memory_order_acquire)) {
        try {
          r = prepare(*q.set, q.ticket, q.from);
          if (r->error.empty()) {
            std::fprintf(stderr,
                         "fivebar-controller: governed run prepared in %.1f ms (%.3f s of path, "
                         "%zu profile points)\n",
                         r->seconds * 1e3, r->trajectory.duration(),
                         r->governor->profile().z.size());
          } else {
            std::fprintf(stderr, "fivebar-controller: preparing the governed run failed: %s\n",
                         r->error.c_str());
          }
        } catch (const std::bad_alloc&) {
          r = nullptr;  // no memory even for the failure: the loop holds until STOP
        }
      }
      q.set->preparing.fetch_sub(1, std::memory_order_acq_rel);
      if (r && !prepared_.push(r)) delete r;  // the loop takes one per cycle: cannot be full
      while (retired_.pop(old)) delete old;
    }
    if (prepareQuit_.load(std::memory_order_acquire)) {
      prepareDone_.store(true, std::memory_order_release);
      return;
    }
    prepareWake_.wait(seen, std::memory_order_acquire);
  }
}

bool ControlLoop::requestPreparation(const LoopCommand& c) {
  // The request carries no allocation: the set (kept alive by its `preparing` count) and the
  // start pose; the preparation thread builds the run from them.
  const std::uint64_t ticket = ++nextTicket_;
  set_->preparing.fetch_add(1, std::memory_order_acq_rel);
  wantedTicket_.store(ticket, std::memory_order_release);
  if (!prepareRequests_.push({ticket, set_, x_})) {
    set_->preparing.fetch_sub(1, std::memory_order_acq_rel);
    wantedTicket_.store(0, std::memory_order_release);
    refuse(c, "START refused: earlier runs are still being prepared (try again)");
    return false;
  }
  preparing_ = ticket;
  wakePreparer();
  return true;
}

void ControlLoop::adoptPrepared(std::uint64_t n) {
  PreparedRun* r = nullptr;
  while (prepared_.pop(r)) {
    if (preparing_ == 0 || r->ticket != preparing_ || state_ != ControllerState::kRunning) {
      retire(r);  // a START cancelled during its preparation
      continue;
    }
    preparing_ = 0;
    wantedTicket_.store(0, std::memory_order_release);
    if (!r->error.empty()) {
      faultWhy_ = "preparing the governed run failed";
      retire(r);
      holdHere();
      setState(ControllerState::kFault, StateReason::kFaultDetected, -1, link::kNoRequest);
      continue;
    }
    // The run starts now, from the pose measured at START (the robot held it meanwhile).
    retire(plan_);
    plan_ = r;
    traj_ = &r->trajectory;
    gov_ = r->governor.get();
    govCursor_ = 0;
    runStart_ = n;
    set_->controller->reset();
  }
}

void ControlLoop::retire(PreparedRun* r) {
  if (!r) return;
  if (!retired_.push(r)) {
    delete r;  // the ring is full (cannot happen at one run per START): free it here
    return;
  }
  wakePreparer();
}

void ControlLoop::endRun() {
  run_.reset();
  traj_ = nullptr;
  gov_ = nullptr;
  retire(plan_);
  plan_ = nullptr;
  if (preparing_ != 0) {
    preparing_ = 0;
    wantedTicket_.store(0, std::memory_order_release);
  }
}

void ControlLoop::startJitterWindow(std::size_t cycles) {
  jitterDone_.store(false, std::memory_order_release);
  overruns_.store(0, std::memory_order_relaxed);
  longestCpu_.store(0, std::memory_order_relaxed);
  jitterWanted_.store(std::min(cycles, periods_.capacity()), std::memory_order_release);
}

JitterStats ControlLoop::jitterStats() const {
  JitterStats s;
  if (!jitterDone_.load(std::memory_order_acquire)) return s;
  std::vector<std::int64_t> v(periods_.begin(), periods_.begin() + static_cast<long>(jitterCount_));
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    const std::size_t i = std::min(
        v.size() - 1,
        static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - (q > 0 ? 1 : 0));
    return static_cast<double>(v[i]);
  };
  s.samples = v.size();
  s.median = at(0.5);
  s.p99 = at(0.99);
  s.p999 = at(0.999);
  s.min = static_cast<double>(v.front());
  s.max = static_cast<double>(v.back());
  s.overruns = overruns_.load();
  s.longestCycleCpu = static_cast<double>(longestCpu_.load());
  return s;
}

void ControlLoop::run() {
  const std::int64_t period = static_cast<std::int64_t>(std::llround(Ts_ * 1e9));
  std::int64_t deadline = nowNs();
  lastWake_ = deadline;
  while (!quit_.load(std::memory_order_relaxed)) {
    const std::int64_t wake = nowNs();
    const std::size_t wanted = jitterWanted_.load(std::memory_order_acquire);
    if (wanted > 0) {
      if (jitterCount_ == 0 && periods_.size() < wanted) periods_.resize(wanted);
      if (jitterCount_ < wanted) {
        periods_[jitterCount_++] = wake - lastWake_;
        if (jitterCount_ == wanted) {
          jitterWanted_.store(0, std::memory_order_release);
          jitterDone_.store(true, std::memory_order_release);
        }
      }
    }
    lastWake_ = wake;
    const std::int64_t cpu0 = clockNs(CLOCK_THREAD_CPUTIME_ID);
    cycleOnce();
    const std::int64_t cpu = clockNs(CLOCK_THREAD_CPUTIME_ID) - cpu0;
    if (jitterCount_ > 0 && !jitterDone_.load(std::memory_order_relaxed) &&
        cpu > longestCpu_.load(std::memory_order_relaxed))
      longestCpu_.store(cpu, std::memory_order_relaxed);
    deadline += period;
    const std::int64_t after = nowNs();
    if (after > deadline) {
      overruns_.fetch_add(1, std::memory_order_relaxed);
      if (after - deadline > 10 * period) deadline = after;  // lost: do not run a burst
    }
    const timespec ts = toTimespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
}

void ControlLoop::holdHere() {
  hold_ = x_;
  set_->controller->reset();
}

void ControlLoop::setState(ControllerState s, StateReason reason, int client, std::uint32_t seq) {
  LoopEvent e;
  e.kind = LoopEvent::Kind::kState;
  e.client = client;
  e.requestSeq = seq;
  e.previous = state_;
  e.state = s;
  e.reason = reason;
  e.cycle = cycle_.load(std::memory_order_relaxed);
  state_ = s;
  stateAtomic_.store(s, std::memory_order_release);
  events_.push(e);
}

void ControlLoop::refuse(const LoopCommand& c, const char* what) {
  LoopEvent e;
  e.kind = LoopEvent::Kind::kRefused;
  e.client = c.client;
  e.requestSeq = c.requestSeq;
  e.state = e.previous = state_;
  e.cycle = cycle_.load(std::memory_order_relaxed);
  std::snprintf(e.text.data(), e.text.size(), "%s", what);
  events_.push(e);
}

void ControlLoop::handle(const LoopCommand& c) {
  if (c.kind == LoopCommandKind::kLinkLost) {
    if (state_ == ControllerState::kArmed || state_ == ControllerState::kRunning) {
      holdHere();
      endRun();
      setState(ControllerState::kSafeHold, c.reason, -1, link::kNoRequest);
    }
    return;
  }
  static constexpr MessageType kTypes[] = {MessageType::kArm, MessageType::kDisarm,
                                           MessageType::kStart, MessageType::kStop,
                                           MessageType::kResetFault};
  const MessageType type = kTypes[static_cast<int>(c.kind)];
  const auto to = link::commandTransition(state_, type);
  char text[160];
  if (!to) {
    std::snprintf(text, sizeof text, "%s refused: not allowed in state %s",
                  std::string(link::messageTypeName(type)).c_str(),
                  std::string(link::controllerStateName(state_)).c_str());
    refuse(c, text);
    return;
  }
  switch (c.kind) {
    case LoopCommandKind::kArm:
      if (!io_->ok()) {
        refuse(c, "ARM refused: the robot reports a fault");
        return;
      }
      holdHere();
      break;
    case LoopCommandKind::kStart:
      endRun();
      if (set_->params.governor.enabled) {
        // Built off the loop (the lookahead profile takes milliseconds per second of path):
        // the run is preparing, the loop holds the pose until the hand-over (adoptPrepared).
        if (!requestPreparation(c)) return;
        break;
      }
      try {
        run_ = std::make_unique<Trajectory>(Trajectory::fromScenario(set_->params.scenario, x_));
        traj_ = run_.get();
        govCursor_ = 0;
      } catch (const std::exception& ex) {
        std::snprintf(text, sizeof text, "START refused: %s", ex.what());
        refuse(c, text);
        return;
      }
      runStart_ = cycle_.load(std::memory_order_relaxed);
      set_->controller->reset();
      break;
    case LoopCommandKind::kStop:
      endRun();
      holdHere();
      break;
    case LoopCommandKind::kResetFault:
      if (!io_->ok()) {
        // A simulator can be put back at the scenario's start; a robot cannot.
        if (!io_->placeAt(set_->trajectory.eval(0).x) || !io_->ok()) {
          refuse(c, "RESET_FAULT refused: the robot still reports a fault");
          return;
        }
      }
      break;
    case LoopCommandKind::kDisarm:
      endRun();
      break;
    case LoopCommandKind::kLinkLost:
      break;
  }
  setState(*to, *to == state_ ? StateReason::kReport : StateReason::kCommanded, c.client,
           c.requestSeq);
}

void ControlLoop::cycleOnce() {
  const std::uint64_t n = cycle_.load(std::memory_order_relaxed);
  // 1. A new parameter set, whole, at the cycle boundary; the controller restarts from the
  //    measured state (reference = the current pose at rest), so the torque does not jump.
  if (ActiveSet* next = pending_.exchange(nullptr, std::memory_order_acq_rel)) {
    set_ = next;
    next->appliedCycle.store(static_cast<std::int64_t>(n), std::memory_order_release);
    published_.store(next, std::memory_order_release);
    hold_ = x_;
    set_->controller->reset();
  }
  // 2. Commands.
  for (int i = 0; i < 8; ++i) {
    LoopCommand c;
    if (!commands_.pop(c)) break;
    handle(c);
  }
  adoptPrepared(n);
  // 3. Measure.
  io_->read(q_, qd_);
  const Controller& ctl = *set_->controller;
  Kinematics kin;
  const bool kinOk = ctl.model().kinematics(q_, kin);
  if (kinOk) {
    x_ = kin.E;
    xd_ = kin.J * qd_;
  }
  // 4. Reference and control.
  Reference ref;
  ref.x = hold_;
  double dist = 0;
  double runT = -1;  // the run's time, while a run is on
  double sdot = 1;   // the reference's path speed (0: a governed run being prepared)
  bool active = state_ == ControllerState::kArmed || state_ == ControllerState::kRunning ||
                state_ == ControllerState::kSafeHold;
  if (state_ == ControllerState::kRunning && preparing_ != 0) sdot = 0;  // holding meanwhile
  if (state_ == ControllerState::kRunning && traj_) {
    const double t = static_cast<double>(n - runStart_) * Ts_;
    runT = t;
    // Governed: the run is complete when its path time (exactly t while sdot has stayed 1) has
    // run through.
    if ((gov_ ? gov_->tau(t) : t) > traj_->duration()) {
      hold_ = traj_->eval(traj_->duration()).x;
      ref.x = hold_;
      endRun();
      setState(ControllerState::kArmed, StateReason::kRunComplete, -1, link::kNoRequest);
    } else {
      ref = gov_ ? gov_->reference(t, govCursor_) : traj_->eval(t);
      if (gov_) sdot = gov_->sdot();
      dist = traj_->project(ref.part, x_).dist;
    }
  }
  ControllerOutput co;
  Vec2 tau = Vec2::Zero();
  if (active) {
    if (!io_->ok() || !kinOk) {
      faultWhy_ = io_->ok() ? "direct kinematics failed" : io_->error();
      endRun();
      setState(ControllerState::kFault, StateReason::kFaultDetected, -1, link::kNoRequest);
      active = false;
    } else {
      co = set_->controller->step(ref, q_, qd_, kin);  // kin: the controller model's, at q_
      const double err = (x_ - ref.x).norm();
      if (!co.ok || !co.tau.allFinite() || !(err <= set_->params.simulation.diverge_error)) {
        faultWhy_ = "tracking error or non-finite controller output";
        endRun();
        setState(ControllerState::kFault, StateReason::kFaultDetected, -1, link::kNoRequest);
        active = false;
      } else {
        tau = co.tau;
        if (gov_ && traj_ && runT >= 0) gov_->update(runT, co.u, co.u_max, err);
      }
    }
  }
  io_->write(active ? tau : Vec2::Zero());
  // 5. Telemetry row (trace columns of core/sim/trace.hpp).
  TelemetryRow row;
  row.cycle = n;
  auto& v = row.values;
  v[kT] = static_cast<double>(n) * Ts_;
  v[kXref] = ref.x.x();
  v[kYref] = ref.x.y();
  v[kVxRef] = ref.xd.x();
  v[kVyRef] = ref.xd.y();
  v[kAxRef] = ref.xdd.x();
  v[kAyRef] = ref.xdd.y();
  v[kX] = x_.x();
  v[kY] = x_.y();
  v[kVx] = xd_.x();
  v[kVy] = xd_.y();
  v[kUx] = active ? co.u.x() : 0.0;
  v[kUy] = active ? co.u.y() : 0.0;
  v[kVxSat] = active ? co.v.x() : 0.0;
  v[kVySat] = active ? co.v.y() : 0.0;
  v[kD] = dist;
  v[kQ1] = q_.x();
  v[kQ2] = q_.y();
  v[kTau1] = active ? tau.x() : 0.0;
  v[kTau2] = active ? tau.y() : 0.0;
  v[kK] = active ? co.k : -1;
  v[kRowSdot] = sdot;
  if (!rows_.push(row)) dropped_.fetch_add(1, std::memory_order_relaxed);
  cycle_.store(n + 1, std::memory_order_release);
}

}  // namespace fivebar::controller
