#pragma once
// Bounded single-producer single-consumer ring (lock-free, no allocation after construction):
// the hand-over between the real-time loop and the network thread.

#include <atomic>
#include <cstddef>
#include <vector>

namespace fivebar::controller {

template <typename T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity) : slots_(capacity + 1) {}
  /// Producer: false (nothing stored) when full.
  bool push(const T& value) {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    const std::size_t n = next(h);
    if (n == tail_.load(std::memory_order_acquire)) return false;
    slots_[h] = value;
    head_.store(n, std::memory_order_release);
    return true;
  }
  /// Consumer: false when empty.
  bool pop(T& value) {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    value = slots_[t];
    tail_.store(next(t), std::memory_order_release);
    return true;
  }

 private:
  std::size_t next(std::size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }
  std::vector<T> slots_;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace fivebar::controller
