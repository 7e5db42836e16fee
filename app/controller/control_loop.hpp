#pragma once
// The real-time loop of fivebar-controller: one thread, one cycle per Ts on an absolute
// CLOCK_MONOTONIC deadline (clock_nanosleep TIMER_ABSTIME). Everything it exchanges with the
// network thread goes through lock-free hand-overs that never block it:
//  - parameter sets: the network thread validates a set and builds its controller, then stores
//    a pointer in `pending_` (atomic exchange); the loop takes it at the start of a cycle, so a
//    set is applied whole at a cycle boundary or not at all;
//  - commands (ARM, START, ..., link loss) and their results: SPSC rings;
//  - telemetry rows: an SPSC ring of 2 s of rows; when it is full, rows are dropped (the row
//    sequence numbers of the subscriptions show the gap);
//  - governed runs (governor.enabled): START hands the start pose to a preparation thread that
//    builds the run's trajectory and governor (the lookahead profile) off the loop and hands
//    the ready run back through an SPSC ring; the loop holds its pose meanwhile (the run is
//    "preparing": state running, sdot 0 in the telemetry) and never waits for it. Finished or
//    cancelled runs go back to that thread to be freed.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "app/controller/robot_io.hpp"
#include "app/controller/spsc_ring.hpp"
#include "core/control/controller.hpp"
#include "core/control/governor.hpp"
#include "core/control/trajectory.hpp"
#include "core/link/controller_state.hpp"
#include "core/link/protocol.hpp"
#include "core/link/telemetry_messages.hpp"
#include "core/params/param_set.hpp"

namespace fivebar::controller {

/// An accepted parameter set with everything the loop needs, built off the real-time thread.
struct ActiveSet {
  ParamSet params;
  std::string json;  ///< canonical JSON text (link section 8.5)
  std::string hash;  ///< sha256 hex of json
  std::unique_ptr<Controller> controller;
  Trajectory trajectory;
  /// Set by the loop: the first cycle computed with this set (-1 until then).
  std::atomic<std::int64_t> appliedCycle{-1};
  /// Runs being prepared from this set (the network thread frees a set only at 0).
  std::atomic<int> preparing{0};
};

/// A governed run built off the loop: the trajectory from the start pose (the approach first)
/// and its governor on it. Not movable: the governor refers to the trajectory.
struct PreparedRun {
  std::uint64_t ticket = 0;  ///< the START it was built for
  Trajectory trajectory;
  std::unique_ptr<Governor> governor;
  std::string error;   ///< non-empty: the preparation failed (why)
  double seconds = 0;  ///< how long the preparation took (wall clock)
};

inline constexpr std::size_t kRowColumns = link::kTraceColumns.size();
/// The row's sdot column (link::kTraceColumns: the one after the 21 of version 1.0/1.1).
inline constexpr std::size_t kRowSdot = link::kTraceColumnsV1;
struct TelemetryRow {
  std::uint64_t cycle = 0;
  std::array<double, kRowColumns> values{};
};

enum class LoopCommandKind : std::uint8_t { kArm, kDisarm, kStart, kStop, kResetFault, kLinkLost };

struct LoopCommand {
  LoopCommandKind kind = LoopCommandKind::kArm;
  int client = -1;
  std::uint32_t requestSeq = link::kNoRequest;
  link::StateReason reason = link::StateReason::kCommanded;  ///< kLinkLost: why
};

struct LoopEvent {
  enum class Kind : std::uint8_t { kState, kRefused } kind = Kind::kState;
  int client = -1;  ///< -1: every client (unsolicited change)
  std::uint32_t requestSeq = link::kNoRequest;
  link::ControllerState state = link::ControllerState::kIdle;
  link::ControllerState previous = link::ControllerState::kIdle;
  link::StateReason reason = link::StateReason::kCommanded;
  std::uint64_t cycle = 0;
  std::array<char, 160> text{};  ///< kRefused: why
};

/// Loop period statistics (ns) over a window of cycles.
struct JitterStats {
  std::size_t samples = 0;
  double median = 0, p99 = 0, p999 = 0, min = 0, max = 0;
  std::uint64_t overruns = 0;
  /// The most CPU time (CLOCK_THREAD_CPUTIME_ID, ns) one cycle's computation took in the window:
  /// unlike the period, not lengthened by preemption on a loaded machine.
  double longestCycleCpu = 0;
};

class ControlLoop {
 public:
  ControlLoop(std::unique_ptr<RobotIo> io, double Ts, ActiveSet* initial);
  ~ControlLoop();

  /// Starts the thread; tries SCHED_FIFO (priority `priority`). Returns the text to log about
  /// the scheduling (granted or why not).
  std::string start(int priority);
  /// Stops the loop thread, then the preparation thread: false when the latter is still inside
  /// a preparation after `wait` (the caller then leaves the process without destructors, as
  /// for the upload workers; a profile cannot be interrupted).
  bool stop(std::chrono::milliseconds wait = std::chrono::milliseconds(24 * 3600 * 1000));

  /// Network thread: hands a set over (applied at the next cycle boundary).
  void submit(ActiveSet* set) { pending_.store(set, std::memory_order_release); }
  ActiveSet* active() const { return published_.load(std::memory_order_acquire); }
  bool command(const LoopCommand& c) { return commands_.push(c); }
  bool nextEvent(LoopEvent& e) { return events_.pop(e); }
  bool nextRow(TelemetryRow& r) { return rows_.pop(r); }

  link::ControllerState state() const { return stateAtomic_.load(std::memory_order_acquire); }
  std::uint64_t cycle() const { return cycle_.load(std::memory_order_acquire); }
  double Ts() const { return Ts_; }
  const std::string& robotKind() const { return robotKind_; }
  std::uint64_t rowsDropped() const { return dropped_.load(std::memory_order_relaxed); }

  /// Starts recording `cycles` loop periods (network thread); jitterReady() once full.
  void startJitterWindow(std::size_t cycles);
  bool jitterReady() const { return jitterDone_.load(std::memory_order_acquire); }
  JitterStats jitterStats() const;

 private:
  void run();
  void cycleOnce();
  void handle(const LoopCommand& c);
  void setState(link::ControllerState s, link::StateReason reason, int client, std::uint32_t seq);
  void refuse(const LoopCommand& c, const char* what);
  void holdHere();
  // Governed runs (the preparation thread and the hand-overs).
  bool requestPreparation(const LoopCommand& c);
  void adoptPrepared(std::uint64_t n);
  void endRun();
  void retire(PreparedRun* r);
  void wakePreparer();
  void prepareLoop();
  PreparedRun* prepare(const ActiveSet& set, std::uint64_t ticket, const Vec2& from) const;

  std::unique_ptr<RobotIo> io_;
  double Ts_;
  std::string robotKind_;
  ActiveSet* set_;
  std::atomic<ActiveSet*> pending_{nullptr};
  std::atomic<ActiveSet*> published_{nullptr};
  SpscRing<LoopCommand> commands_{256};
  SpscRing<LoopEvent> events_{256};
  SpscRing<TelemetryRow> rows_;
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<link::ControllerState> stateAtomic_{link::ControllerState::kIdle};
  std::atomic<std::uint64_t> cycle_{0};
  std::atomic<bool> quit_{false};
  std::thread thread_;

  // Loop-only state.
  link::ControllerState state_ = link::ControllerState::kIdle;
  Vec2 q_ = Vec2::Zero(), qd_ = Vec2::Zero(), x_ = Vec2::Zero(), xd_ = Vec2::Zero();
  Vec2 hold_ = Vec2::Zero();
  /// The run's trajectory while a run is on: run_ (ungoverned: built on START) or
  /// plan_->trajectory (governed: built by the preparation thread).
  const Trajectory* traj_ = nullptr;
  std::unique_ptr<Trajectory> run_;
  /// A governed run (governor.enabled; docs/governor.md): its trajectory and governor, owned
  /// by the loop from the hand-over on, freed by the preparation thread.
  PreparedRun* plan_ = nullptr;
  Governor* gov_ = nullptr;
  /// The ticket of the START being prepared (0: none).
  std::uint64_t preparing_ = 0;
  std::uint64_t nextTicket_ = 0;
  std::size_t govCursor_ = 0;
  std::uint64_t runStart_ = 0;
  std::string faultWhy_;

  // Jitter window.
  std::vector<std::int64_t> periods_;
  std::atomic<std::size_t> jitterWanted_{0};
  std::size_t jitterCount_ = 0;
  std::atomic<bool> jitterDone_{false};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::int64_t> longestCpu_{0};
  std::int64_t lastWake_ = 0;

  // The preparation thread of governed runs.
  struct PrepareRequest {
    std::uint64_t ticket = 0;
    ActiveSet* set = nullptr;  ///< its `preparing` count held for the request
    Vec2 from = Vec2::Zero();
  };
  SpscRing<PrepareRequest> prepareRequests_{4};
  SpscRing<PreparedRun*> prepared_{4};
  SpscRing<PreparedRun*> retired_{64};
  std::atomic<std::uint64_t> wantedTicket_{0};  ///< the loop's preparing_: stale requests skipped
  std::atomic<std::uint32_t> prepareWake_{0};
  std::atomic<bool> prepareQuit_{false};
  std::atomic<bool> prepareDone_{false};  ///< the preparation thread has returned
  std::thread preparer_;
};

}  // namespace fivebar::controller
