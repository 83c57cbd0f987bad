#include <vantage/executor.hpp>

#include <algorithm>
#include <exception>

#include <rosgraph_msgs/msg/clock.hpp>

#include <vantage/node.hpp>

namespace vantage {

namespace {

// Runs one callback; an exception is logged with the node's name and swallowed so that one
// faulty component cannot take the process down.
template <typename F>
void guarded(Node& node, const char* what, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    node.logger().error("{} callback threw: {}", what, e.what());
  } catch (...) {
    node.logger().error("{} callback threw a non-standard exception", what);
  }
}

}  // namespace

Executor::Executor(std::shared_ptr<Context> context)
    : context_(context ? std::move(context) : Context::default_context()) {
  context_->add_shutdown_signal(&signal_);
}

Executor::~Executor() {
  context_->remove_shutdown_signal(&signal_);
  std::lock_guard lock(nodes_mutex_);
  for (Node* n : nodes_) n->detach_executor(this, &signal_);
}

void Executor::add_node(Node& node) {
  {
    std::lock_guard lock(nodes_mutex_);
    if (std::find(nodes_.begin(), nodes_.end(), &node) != nodes_.end()) return;
    nodes_.push_back(&node);
  }
  node.attach_executor(this, &signal_);
  signal_.notify();
}

void Executor::remove_node(Node& node) {
  {
    std::lock_guard lock(nodes_mutex_);
    std::erase(nodes_, &node);
  }
  node.detach_executor(this, &signal_);
  // Wait for a callback of this node that another thread may be running.
  std::lock_guard wait(node.callback_mutex());
}

std::vector<Node*> Executor::nodes_snapshot() {
  std::lock_guard lock(nodes_mutex_);
  return nodes_;
}

bool Executor::should_stop() const { return canceled_.load() || !context_->ok(); }

void Executor::cancel() {
  canceled_.store(true);
  signal_.notify();
}

bool Executor::try_execute_inline(Node& node, detail::Waitable& waitable) {
  if (!allow_inline_ || idle_.load(std::memory_order_acquire) == Idle::kBusy) return false;
  std::unique_lock run(run_mutex_, std::try_to_lock);
  if (!run.owns_lock()) return false;
  const Idle idle = idle_.load(std::memory_order_acquire);
  if (idle == Idle::kBusy) return false;
  std::shared_ptr<detail::Waitable> keep = waitable.weak_from_this().lock();
  if (!keep) return false;
  std::unique_lock callbacks(node.callback_mutex(), std::try_to_lock);
  if (!callbacks.owns_lock()) return false;
  guarded(node, "subscription", [&] { waitable.execute(); });
  callbacks.unlock();
  run.unlock();
  // A caller waiting in spin_once/spin_until re-checks its condition; more queued work needs
  // the executor thread too.
  if (idle == Idle::kWaitingForCaller || waitable.has_work()) signal_.notify();
  return true;
}

void Executor::wait_idle(std::uint64_t seen, Duration timeout, Idle why) {
  idle_.store(why, std::memory_order_release);
  signal_.wait(seen, timeout);
  idle_.store(Idle::kBusy, std::memory_order_release);
}

std::unique_lock<std::mutex> Executor::lock_member(Node* node) {
  // Membership and the callback lock are taken together under nodes_mutex_: remove_node() erases
  // first and then waits for the callback lock, so once it returns no thread touches the node.
  // A node whose callback runs on another thread is skipped; it is visited again next round.
  std::lock_guard lock(nodes_mutex_);
  if (std::find(nodes_.begin(), nodes_.end(), node) == nodes_.end()) return {};
  return std::unique_lock(node->callback_mutex(), std::try_to_lock);
}

bool Executor::run_ready() {
  thread_local std::vector<std::shared_ptr<detail::Waitable>> waitables;
  thread_local std::vector<std::shared_ptr<Timer>> timers;
  std::unique_lock serial(run_mutex_, std::defer_lock);
  if (allow_inline_) serial.lock();
  bool ran = false;
  for (Node* node : nodes_snapshot()) {
    // The node may have been removed (and destroyed) since the snapshot: it is only touched once
    // its callback lock is held while it is still a member, which remove_node() waits for.
    std::unique_lock callbacks = lock_member(node);
    if (!callbacks.owns_lock()) continue;
    waitables.clear();
    timers.clear();
    node->collect_ready(waitables, timers);
    for (auto& t : timers) {
      guarded(*node, "timer", [&] { t->fire(); });
      ran = true;
    }
    for (auto& w : waitables) {
      bool executed = false;
      guarded(*node, "subscription/service", [&] { executed = w->execute(); });
      ran = ran || executed;
    }
    waitables.clear();
    timers.clear();
  }
  return ran;
}

Duration Executor::time_to_next_wall_deadline() {
  Duration best(-1);
  for (Node* node : nodes_snapshot()) {
    for (const auto& t : node->entities().timers) {
      if (t->is_canceled() || t->clock().type() == ClockType::kSimulated) continue;
      const Duration d = std::max(Duration(0), t->next_deadline() - t->clock().now());
      if (best.count() < 0 || d < best) best = d;
    }
  }
  return best;
}

bool Executor::spin_once(Duration timeout) {
  const std::uint64_t seen = signal_.generation();
  if (run_ready()) return true;
  Duration wait = time_to_next_wall_deadline();
  if (wait.count() < 0 || wait > timeout) wait = timeout;
  wait_idle(seen, wait, Idle::kWaitingForCaller);
  return run_ready();
}

void Executor::spin_some() {
  while (run_ready() && !should_stop()) {
  }
}

bool Executor::spin_until(const std::function<bool()>& done, Duration timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= end || should_stop()) {
      canceled_.store(false);
      return done();
    }
    spin_once(std::min<Duration>(end - now, std::chrono::milliseconds(50)));
  }
  return true;
}

SingleThreadedExecutor::SingleThreadedExecutor(std::shared_ptr<Context> context)
    : Executor(std::move(context)) {
  allow_inline_ = true;
}

void SingleThreadedExecutor::spin() {
  while (!should_stop()) {
    const std::uint64_t seen = signal_.generation();
    if (run_ready()) continue;
    if (should_stop()) break;
    wait_idle(seen, time_to_next_wall_deadline(), Idle::kSpinning);
  }
  canceled_.store(false);
}

MultiThreadedExecutor::MultiThreadedExecutor(std::size_t threads, std::shared_ptr<Context> context)
    : Executor(std::move(context)),
      threads_(threads > 0 ? threads : std::max(2u, std::thread::hardware_concurrency())) {}

void MultiThreadedExecutor::spin() {
  auto loop = [this] {
    while (!should_stop()) {
      const std::uint64_t seen = signal_.generation();
      if (run_ready()) continue;
      if (should_stop()) break;
      Duration wait = time_to_next_wall_deadline();
      // Another thread may hold a node with pending work: look again soon.
      if (wait.count() < 0 || wait > std::chrono::milliseconds(5)) wait = std::chrono::milliseconds(5);
      signal_.wait(seen, wait);
    }
  };
  std::vector<std::thread> workers;
  for (std::size_t i = 1; i < threads_; ++i) workers.emplace_back(loop);
  loop();
  for (auto& w : workers) w.join();
  canceled_.store(false);
}

// ---------------------------------------------------------------------------------------------
struct SimulationExecutor::ClockPublisher {
  explicit ClockPublisher(const std::shared_ptr<Context>& context) {
    NodeOptions options;
    options.context = context;
    options.start_parameter_services = false;
    node = std::make_unique<Node>("simulation_clock", options);
    publisher = node->create_publisher<rosgraph_msgs::msg::Clock>("/clock", QoS::default_qos());
  }
  void publish(Time t) {
    rosgraph_msgs::msg::Clock c;
    c.clock().sec(t.sec());
    c.clock().nanosec(t.nanosec());
    publisher->publish(std::move(c));
  }
  std::unique_ptr<Node> node;
  std::shared_ptr<Publisher<rosgraph_msgs::msg::Clock>> publisher;
};

SimulationExecutor::SimulationExecutor(SimulationOptions options, std::shared_ptr<Context> context)
    : Executor(std::move(context)), options_(options) {
  if (options_.clock_publish_period.count() > 0) {
    clock_publisher_ = std::make_unique<ClockPublisher>(context_);
  }
  Clock& clock = context_->sim_clock();
  if (!clock.started()) clock.set_time(Time(0));
}

SimulationExecutor::~SimulationExecutor() = default;

Time SimulationExecutor::now() const { return context_->sim_clock().now(); }

bool SimulationExecutor::step(Time limit) {
  Clock& clock = context_->sim_clock();
  // Everything that is ready at the current time runs first, in node order.
  while (run_ready()) {
    if (should_stop()) return false;
  }
  Time next(INT64_MAX);
  for (Node* node : nodes_snapshot()) {
    for (const auto& t : node->entities().timers) {
      if (t->is_canceled() || t->clock().type() != ClockType::kSimulated) continue;
      next = std::min(next, t->next_deadline());
    }
  }
  if (clock_publisher_) {
    const Time now = clock.now();
    const Duration p = options_.clock_publish_period;
    next = std::min(next, Time((now.nanoseconds() / p.count() + 1) * p.count()));
  }
  if (next > limit) {
    if (limit.nanoseconds() == INT64_MAX) {
      // No timer at all: only messages from outside can bring work.
      const std::uint64_t seen = signal_.generation();
      if (!run_ready()) signal_.wait(seen, std::chrono::milliseconds(100));
      return true;
    }
    clock.set_time(limit);
    return false;
  }
  if (options_.real_time_factor > 0.0) {
    const auto to_wall = [&](Duration d) {
      return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double, std::nano>(static_cast<double>(d.count()) /
                                                   options_.real_time_factor));
    };
    const auto wall_now = std::chrono::steady_clock::now();
    // (Re)anchor at the start and after falling more than a second behind: no catch-up burst.
    if (!wall_anchor_ ||
        *wall_anchor_ + to_wall(clock.now() - sim_anchor_) < wall_now - std::chrono::seconds(1)) {
      wall_anchor_ = wall_now;
      sim_anchor_ = clock.now();
    }
    const auto target = *wall_anchor_ + to_wall(next - sim_anchor_);
    while (std::chrono::steady_clock::now() < target && !should_stop()) {
      const std::uint64_t seen = signal_.generation();
      if (run_ready()) continue;
      // The target may have passed since the check: a negative wait would be endless.
      const auto left = target - std::chrono::steady_clock::now();
      if (left <= std::chrono::steady_clock::duration::zero()) break;
      signal_.wait(seen, std::chrono::duration_cast<Duration>(left));
    }
  }
  clock.set_time(next);
  if (clock_publisher_ && next.nanoseconds() % options_.clock_publish_period.count() == 0) {
    clock_publisher_->publish(next);
  }
  return true;
}

void SimulationExecutor::run_until(Time t) {
  while (!should_stop() && now() < t) {
    if (!step(t)) break;
  }
  while (!should_stop() && run_ready()) {
  }
  canceled_.store(false);
}

void SimulationExecutor::spin() {
  const Time end = options_.end_time.count() > 0 ? Time(options_.end_time.count()) : Time(INT64_MAX);
  while (!should_stop() && now() < end) {
    step(end);
  }
  // Callbacks due exactly at the end time still run.
  while (!should_stop() && run_ready()) {
  }
  canceled_.store(false);
}

}  // namespace vantage
