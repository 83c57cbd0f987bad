#pragma once
// Executors run the callbacks of nodes: subscriptions, timers, services, clients. A callback
// that throws is logged with the node's name and does not stop the executor.
//
// - SingleThreadedExecutor: one thread, callbacks in arrival order.
// - MultiThreadedExecutor: N threads; callbacks of one node never overlap, different nodes run
//   in parallel.
// - SimulationExecutor: discrete-event simulated time, deterministic: it runs every ready
//   callback, then moves the simulated clock to the next timer deadline (as fast as possible,
//   or paced at a real-time factor) and publishes /clock for other processes.

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <vantage/clock.hpp>
#include <vantage/context.hpp>
#include <vantage/detail/entities.hpp>

namespace vantage {

class Node;
class Timer;

class Executor {
 public:
  explicit Executor(std::shared_ptr<Context> context = nullptr);
  virtual ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// The node must outlive its membership (remove it before destroying it). Thread safe;
  /// remove_node waits until no callback of that node is running.
  void add_node(Node& node);
  void remove_node(Node& node);

  /// Runs callbacks until cancel() or the context shuts down. A cancel() that comes before the
  /// call ends it at once; each cancel() ends one spin.
  virtual void spin() = 0;
  /// Runs ready work once, waiting up to `timeout` for some; true when something ran.
  bool spin_once(Duration timeout);
  /// Runs everything that is ready now, without waiting.
  void spin_some();
  /// Spins until `done()` or the timeout; true when done() became true.
  bool spin_until(const std::function<bool()>& done, Duration timeout);
  void cancel();
  bool canceled() const { return canceled_.load(); }

  /// Transport threads call this for a message that just arrived from another process: when
  /// the executor is idle and allows it, the callback runs right here (saving a thread
  /// wake-up), still serialized with every other callback of the executor. False when the
  /// message must wait for the executor thread.
  bool try_execute_inline(Node& node, detail::Waitable& waitable);

 protected:
  enum class Idle : int { kBusy, kSpinning, kWaitingForCaller };
  void wait_idle(std::uint64_t seen, Duration timeout, Idle why);
  /// One pass over the nodes, skipping nodes whose callbacks are running on another thread and
  /// nodes removed during the pass. Returns true when something ran.
  bool run_ready();
  /// The node's callback lock if it is still a member and not busy; otherwise an empty lock.
  std::unique_lock<std::mutex> lock_member(Node* node);
  /// Time until the earliest timer deadline on a wall clock (negative: none).
  Duration time_to_next_wall_deadline();
  std::vector<Node*> nodes_snapshot();
  bool should_stop() const;

  std::shared_ptr<Context> context_;
  WakeSignal signal_;
  std::atomic<bool> canceled_{false};
  /// Only executors whose callbacks are serialized by run_mutex_ lend themselves to inline
  /// delivery (the single-threaded one).
  bool allow_inline_ = false;
  std::atomic<Idle> idle_{Idle::kBusy};
  std::mutex run_mutex_;

  std::mutex nodes_mutex_;
  std::vector<Node*> nodes_;
};

class SingleThreadedExecutor : public Executor {
 public:
  explicit SingleThreadedExecutor(std::shared_ptr<Context> context = nullptr);
  void spin() override;
};

class MultiThreadedExecutor : public Executor {
 public:
  explicit MultiThreadedExecutor(std::size_t threads = 0, std::shared_ptr<Context> context = nullptr);
  void spin() override;

 private:
  std::size_t threads_;
};

struct SimulationOptions {
  /// 0: as fast as possible; 1: real time; 2: twice real time ...
  double real_time_factor = 0.0;
  /// Simulated time at which spin() returns (0: never).
  Duration end_time{0};
  /// Period of /clock messages for other processes (simulated time; 0: none).
  Duration clock_publish_period = std::chrono::milliseconds(10);
};

class SimulationExecutor : public Executor {
 public:
  explicit SimulationExecutor(SimulationOptions options = {},
                              std::shared_ptr<Context> context = nullptr);
  ~SimulationExecutor() override;
  void spin() override;
  /// Advances simulated time to `t` (running everything due on the way) and returns.
  void run_until(Time t);
  Time now() const;

 private:
  bool step(Time limit);
  struct ClockPublisher;
  SimulationOptions options_;
  std::unique_ptr<ClockPublisher> clock_publisher_;
  /// Real-time pacing: simulated time sim_anchor_ is due at wall time wall_anchor_, so that the
  /// time callbacks take does not add up from step to step.
  std::optional<std::chrono::steady_clock::time_point> wall_anchor_;
  Time sim_anchor_;
};

}  // namespace vantage
