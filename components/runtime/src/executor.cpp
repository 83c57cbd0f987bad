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
  for (Node* n : nodes_) n->detach_signal(&signal_);
}

void Executor::add_node(Node& node) {
  {
    std::lock_guard lock(nodes_mutex_);
    if (std::find(nodes_.begin(), nodes_.end(), &node) != nodes_.end()) return;
    nodes_.push_back(&node);
  }
  node.attach_signal(&signal_);
  signal_.notify();
}

void Executor::remove_node(Node& node) {
  {
    std::lock_guard lock(nodes_mutex_);
    std::erase(nodes_, &node);
  }
  node.detach_signal(&signal_);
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

bool Executor::run_ready(bool lock_nodes) {
  thread_local std::vector<std::shared_ptr<detail::Waitable>> waitables;
  thread_local std::vector<std::shared_ptr<Timer>> timers;
  bool ran = false;
  for (Node* node : nodes_snapshot()) {
    std::unique_lock callbacks(node->callback_mutex(), std::defer_lock);
    if (lock_nodes) {
      if (!callbacks.try_lock()) continue;
    } else {
      callbacks.lock();
    }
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

void Executor::wait_for_work(Duration max_wait) {
  const std::uint64_t seen = signal_.generation();
  if (run_ready(false)) return;
  Duration timeout = time_to_next_wall_deadline();
  if (max_wait.count() >= 0 && (timeout.count() < 0 || max_wait < timeout)) timeout = max_wait;
  if (should_stop()) return;
  signal_.wait(seen, timeout);
}

bool Executor::spin_once(Duration timeout) {
  const std::uint64_t seen = signal_.generation();
  if (run_ready(false)) return true;
  Duration wait = time_to_next_wall_deadline();
  if (wait.count() < 0 || wait > timeout) wait = timeout;
  signal_.wait(seen, wait);
  return run_ready(false);
}

void Executor::spin_some() {
  while (run_ready(false) && !should_stop()) {
  }
}

bool Executor::spin_until(const std::function<bool()>& done, Duration timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= end || should_stop()) return done();
    spin_once(std::min<Duration>(end - now, std::chrono::milliseconds(50)));
  }
  return true;
}

void SingleThreadedExecutor::spin() {
  canceled_.store(false);
  while (!should_stop()) {
    const std::uint64_t seen = signal_.generation();
    if (run_ready(false)) continue;
    if (should_stop()) break;
    signal_.wait(seen, time_to_next_wall_deadline());
  }
}

MultiThreadedExecutor::MultiThreadedExecutor(std::size_t threads, std::shared_ptr<Context> context)
    : Executor(std::move(context)),
      threads_(threads > 0 ? threads : std::max(2u, std::thread::hardware_concurrency())) {}

void MultiThreadedExecutor::spin() {
  canceled_.store(false);
  auto loop = [this] {
    while (!should_stop()) {
      const std::uint64_t seen = signal_.generation();
      if (run_ready(true)) continue;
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
  while (run_ready(false)) {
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
      if (!run_ready(false)) signal_.wait(seen, std::chrono::milliseconds(100));
      return true;
    }
    clock.set_time(limit);
    return false;
  }
  if (options_.real_time_factor > 0.0) {
    const Duration sim_ahead = next - clock.now();
    const auto wall = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double, std::nano>(sim_ahead.count() / options_.real_time_factor));
    const auto target = std::chrono::steady_clock::now() + wall;
    while (std::chrono::steady_clock::now() < target && !should_stop()) {
      const std::uint64_t seen = signal_.generation();
      if (run_ready(false)) continue;
      signal_.wait(seen, std::chrono::duration_cast<Duration>(target - std::chrono::steady_clock::now()));
    }
  }
  clock.set_time(next);
  if (clock_publisher_ && next.nanoseconds() % options_.clock_publish_period.count() == 0) {
    clock_publisher_->publish(next);
  }
  return true;
}

void SimulationExecutor::run_until(Time t) {
  canceled_.store(false);
  while (!should_stop() && now() < t) {
    if (!step(t)) break;
  }
  while (run_ready(false) && !should_stop()) {
  }
}

void SimulationExecutor::spin() {
  canceled_.store(false);
  const Time end = options_.end_time.count() > 0 ? Time(options_.end_time.count()) : Time(INT64_MAX);
  while (!should_stop() && now() < end) {
    step(end);
  }
}

}  // namespace vantage
