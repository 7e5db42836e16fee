#include "core/link/error_budget.hpp"

namespace fivebar::link {

bool ErrorBudget::record(Clock::time_point now) {
  while (!times_.empty() && now - times_.front() >= kWindow) {
    times_.pop_front();
  }
  times_.push_back(now);
  return times_.size() >= kMaxErrors;
}

}  // namespace fivebar::link
