#pragma once
// The receiving endpoint's budget of recoverable errors after WELCOME (docs/link-protocol.md,
// section 4): the 5th error within any 10 s closes the connection with TOO_MANY_ERRORS.

#include <chrono>
#include <cstddef>
#include <deque>

namespace fivebar::link {

class ErrorBudget {
 public:
  using Clock = std::chrono::steady_clock;

  static constexpr std::size_t kMaxErrors = 5;
  static constexpr std::chrono::seconds kWindow{10};

  /// Records one error at `now`; true when this error exhausts the budget (close the link).
  bool record(Clock::time_point now);
  /// Errors recorded within the window ending at the latest record().
  std::size_t recent() const { return times_.size(); }
  void reset() { times_.clear(); }

 private:
  std::deque<Clock::time_point> times_;
};

}  // namespace fivebar::link
