#pragma once
// Validation of uploaded parameter sets off the network thread (docs/controller.md, "Uploads"):
// validateUpload judges one SET_PARAMS text under a time and size budget and builds the
// controller of an accepted set; UploadWorkers runs it on a small pool of threads, so that the
// network thread only hands jobs over and collects verdicts (it never waits for one).
//
// The budget: the text is at most one frame (1 MiB); a scenario has at most kMaxUploadSegments
// segments; the whole validation, queueing included, has `time` (default 2 s), checked between
// the stages here and enforced by the network thread, which refuses a set still unjudged at its
// deadline (naming the budget) and drops the late verdict. The controller never opens a path
// named by a client: a set with a non-empty scenario.file is refused, naming the field.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/controller/control_loop.hpp"
#include "app/controller/envelope.hpp"
#include "core/link/params_messages.hpp"
#include "core/params/param_set.hpp"

namespace fivebar::controller {

inline constexpr std::size_t kMaxUploadSegments = 20000;
inline constexpr std::chrono::milliseconds kDefaultUploadBudget{2000};

/// Builds an ActiveSet from an already validated set (canonical text and hash of toJson(p)).
std::unique_ptr<ActiveSet> makeActiveSet(const ParamSet& p);

/// What an upload is judged against.
struct UploadRules {
  Envelope envelope = Envelope::builtin();
  double Ts = 0.00025;    ///< the loop's sample time: controller.Ts must equal it
  std::string plantType;  ///< the controller's plant: plant.type must equal it
  std::chrono::milliseconds budget = kDefaultUploadBudget;
};

struct UploadVerdict {
  /// Accepted: the set, its controller and trajectory built, json/hash of the client's text.
  std::unique_ptr<ActiveSet> set;
  /// Refused: every violation found (at most 256).
  std::vector<link::ParamViolation> violations;
  /// Could not be judged (INTERNAL): why.
  std::string failure;
};

/// The violation of a validation over its time budget.
link::ParamViolation overBudget(std::chrono::milliseconds budget);

/// Judges one upload; `deadline` is checked between the stages. Never throws.
UploadVerdict validateUpload(const std::string& json, const UploadRules& rules,
                             std::chrono::steady_clock::time_point deadline);

class UploadWorkers {
 public:
  using Clock = std::chrono::steady_clock;
  struct Result {
    std::uint64_t job = 0;
    UploadVerdict verdict;
  };

  UploadWorkers(UploadRules rules, std::size_t threads = 2);
  ~UploadWorkers();
  UploadWorkers(const UploadWorkers&) = delete;
  UploadWorkers& operator=(const UploadWorkers&) = delete;

  const UploadRules& rules() const { return rules_; }
  /// Queues a job; its deadline is now + rules.budget. Returns the job number.
  std::uint64_t submit(std::string json, Clock::time_point now);
  /// A finished job's verdict, if any (never waits).
  std::optional<Result> poll();
  /// Asks the threads to stop and joins those that finish within `wait`; false if one is still
  /// inside a validation (the caller then leaves the process without destructors).
  bool stop(std::chrono::milliseconds wait);

 private:
  struct Job {
    std::uint64_t id = 0;
    std::string json;
    Clock::time_point deadline;
  };
  struct Shared {
    std::mutex mutex;
    std::condition_variable wake;
    std::deque<Job> jobs;
    std::deque<Result> results;
    std::size_t busy = 0;
    std::size_t running = 0;
    bool quit = false;
  };
  static void work(std::shared_ptr<Shared> shared, UploadRules rules);

  UploadRules rules_;
  std::shared_ptr<Shared> shared_;
  std::vector<std::thread> threads_;
  std::uint64_t nextJob_ = 1;
  bool stopped_ = false;
};

}  // namespace fivebar::controller
