#pragma once
// Clocks. A node reads time from its clock: system time, or simulated time when the node has
// use_sim_time set (time then comes from /clock or from a simulation executor in the process).

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <vector>

#include <vantage/base/time.hpp>

namespace vantage {

class WakeSignal;

enum class ClockType {
  kSystem,     ///< wall time, nanoseconds since the Unix epoch
  kSteady,     ///< monotonic time since an arbitrary point (wall timers)
  kSimulated,  ///< set by /clock or a simulation executor; 0 until the first update
};

class Clock {
 public:
  explicit Clock(ClockType type) : type_(type) {}
  Clock(const Clock&) = delete;
  Clock& operator=(const Clock&) = delete;

  ClockType type() const { return type_; }
  Time now() const;

  /// Sets simulated time (ignored by other clocks) and wakes the executors waiting on it.
  void set_time(Time t);
  /// True once a simulated clock has received a time; always true for the other clocks.
  bool started() const;

  /// Executors waiting on timers of this clock are woken when simulated time moves.
  void add_listener(WakeSignal* signal);
  void remove_listener(WakeSignal* signal);

 private:
  ClockType type_;
  std::atomic<std::int64_t> sim_ns_{0};
  std::atomic<bool> started_{false};
  mutable std::mutex listeners_mutex_;
  std::vector<WakeSignal*> listeners_;
};

/// A wake-up condition shared by the entities of an executor: anything that makes work
/// available notifies it.
class WakeSignal {
 public:
  void notify();
  /// Waits until notified after `seen` or until `timeout` (negative: forever). Returns the
  /// current generation.
  std::uint64_t wait(std::uint64_t seen, Duration timeout);
  std::uint64_t generation() const { return generation_.load(std::memory_order_acquire); }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::atomic<std::uint64_t> generation_{0};
};

}  // namespace vantage
