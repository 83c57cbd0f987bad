#pragma once
// Periodic timers on a clock: the node clock (simulated time follows /clock or a simulation
// executor) or the steady clock (wall timers).

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>

#include <vantage/clock.hpp>

namespace vantage {

class Node;

class Timer {
 public:
  Timer(Node& node, Clock& clock, Duration period, std::function<void()> callback);

  void cancel() { canceled_.store(true); }
  bool is_canceled() const { return canceled_.load(); }
  /// Restarts the period from now.
  void reset();
  Duration period() const { return period_; }
  Clock& clock() const { return clock_; }
  Node& node() const { return node_; }

  // Executor interface.
  Time next_deadline() const;
  bool is_ready() const;
  /// Runs the callback and schedules the next period (missed periods are skipped).
  void fire();
  /// Creation order, for deterministic tie-breaking between timers due at the same time.
  std::uint64_t sequence() const { return sequence_; }

 private:
  Node& node_;
  Clock& clock_;
  Duration period_;
  std::function<void()> callback_;
  mutable std::mutex mutex_;
  mutable Time next_;
  mutable bool started_ = false;  // a simulated clock starts at its first time
  std::atomic<bool> canceled_{false};
  std::uint64_t sequence_;
};

}  // namespace vantage
