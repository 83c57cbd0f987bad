#pragma once
// The executor side of nodes and timers, for the runtime's executors, entities (subscriptions,
// services, clients, timers) and transports. Component code uses the public API of node.hpp and
// timer.hpp and never needs this header.
//
// NodeCore holds what an executor needs from a node: the live entities, the lock that keeps the
// node's callbacks from running concurrently, and the executor the node belongs to (woken when
// an entity has work). NodeAccess and TimerAccess are the friends through which the runtime
// reaches the private parts of Node and Timer.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <vector>

#include <vantage/clock.hpp>
#include <vantage/detail/entities.hpp>
#include <vantage/node.hpp>
#include <vantage/timer.hpp>

namespace vantage {

class Executor;

namespace detail {

class NodeCore {
 public:
  explicit NodeCore(Node& node) : node_(node) {}
  NodeCore(const NodeCore&) = delete;
  NodeCore& operator=(const NodeCore&) = delete;

  struct Entities {
    std::vector<std::shared_ptr<Waitable>> waitables;
    std::vector<std::shared_ptr<Timer>> timers;
  };
  /// The live entities (expired ones are pruned).
  Entities entities();
  /// Appends the timers that are due and the waitables that have work.
  void collect_ready(std::vector<std::shared_ptr<Waitable>>& waitables,
                     std::vector<std::shared_ptr<Timer>>& timers);
  /// Changes whenever an entity is added.
  std::uint64_t entities_version() const;
  void add_waitable(const std::shared_ptr<Waitable>& waitable);
  void add_timer(const std::shared_ptr<Timer>& timer);

  void attach_executor(Executor* executor, WakeSignal* signal);
  void detach_executor(Executor* executor, WakeSignal* signal);
  /// The executor the node was added to (nullptr: none).
  Executor* executor();
  /// Wakes the executor of the node (something became ready).
  void notify();
  /// A message from another process is ready on `waitable`: run it now if the executor is
  /// idle (see Executor::try_execute_inline), else wake the executor.
  void deliver_from_transport(Waitable& waitable);
  /// Callbacks of one node never run concurrently.
  std::mutex& callback_mutex() { return callback_mutex_; }

 private:
  Node& node_;
  mutable std::mutex mutex_;
  std::vector<std::weak_ptr<Waitable>> waitables_;
  std::vector<std::weak_ptr<Timer>> timers_;
  std::uint64_t version_ = 0;
  std::atomic<WakeSignal*> signal_{nullptr};
  // Transport threads hold it shared while they deliver inline; detaching waits for them.
  std::shared_mutex executor_mutex_;
  Executor* executor_ = nullptr;
  std::mutex callback_mutex_;
};

struct NodeAccess {
  static NodeCore& core(Node& node) { return *node.core_; }
};

struct TimerAccess {
  static Time next_deadline(const Timer& timer) { return timer.next_deadline(); }
  static bool is_ready(const Timer& timer) { return timer.is_ready(); }
  /// Runs the callback and schedules the next period (missed periods are skipped).
  static void fire(Timer& timer) { timer.fire(); }
  /// Creation order, for deterministic tie-breaking between timers due at the same time.
  static std::uint64_t sequence(const Timer& timer) { return timer.sequence(); }
};

}  // namespace detail
}  // namespace vantage
