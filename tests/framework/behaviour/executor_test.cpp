// Executors: timers on the steady and on a simulated clock, SimulationExecutor determinism,
// MultiThreadedExecutor exclusion per node and parallelism across nodes, spin_until and
// spin_once timeouts, cancel and shutdown, removing a node while spinning.

#include <atomic>
#include <mutex>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vantage/executor.hpp>
#include <vantage/node.hpp>

#include "test_support.hpp"
#include <rosgraph_msgs/msg/clock.hpp>
#include <std_msgs/msg/int32.hpp>
#include <std_msgs/msg/string.hpp>

namespace vantage {
namespace {

using namespace std::chrono_literals;
using std_msgs::msg::Int32;
using testing::wait_for;

NodeOptions options_for(const std::shared_ptr<Context>& context, bool sim_time = false) {
  NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  if (sim_time) o.parameter_overrides = {{"use_sim_time", ParameterValue(true), "test"}};
  return o;
}

using SteadyTime = std::chrono::steady_clock::time_point;

// --------------------------------------------------------------------------------------------
// Timers

TEST(TimerTest, WallTimerFiresAtItsPeriodAndNeverEarly) {
  auto context = testing::make_context(false);
  Node node("wall", options_for(context));
  std::vector<SteadyTime> fired;
  const SteadyTime start = std::chrono::steady_clock::now();
  auto timer =
      node.create_wall_timer(20ms, [&] { fired.push_back(std::chrono::steady_clock::now()); });
  SingleThreadedExecutor executor(context);
  executor.add_node(node);
  EXPECT_TRUE(executor.spin_until([&] { return fired.size() >= 10; }, 5s));
  ASSERT_GE(fired.size(), 10u);
  // The k-th firing is due at start + k * period: never before it.
  for (std::size_t k = 0; k < fired.size(); ++k) {
    EXPECT_GE(fired[k] - start, (k + 1) * 20ms - 1ms) << "firing " << k;
  }
  // Ten periods take about 200 ms: far less than a second even on a loaded host.
  EXPECT_LT(fired[9] - start, 1000ms);
  EXPECT_EQ(timer->period(), Duration(20ms));
}

TEST(TimerTest, CanceledTimerStopsAndResetRestartsIt) {
  auto context = testing::make_context(false);
  Node node("cancel", options_for(context));
  int count = 0;
  auto timer = node.create_wall_timer(5ms, [&] { ++count; });
  SingleThreadedExecutor executor(context);
  executor.add_node(node);
  ASSERT_TRUE(executor.spin_until([&] { return count >= 2; }, 2s));
  timer->cancel();
  EXPECT_TRUE(timer->is_canceled());
  const int at_cancel = count;
  executor.spin_until([] { return false; }, 50ms);
  EXPECT_EQ(count, at_cancel);
  timer->reset();
  EXPECT_TRUE(executor.spin_until([&] { return count > at_cancel; }, 2s));
}

TEST(TimerTest, DestroyedTimerNoLongerFires) {
  auto context = testing::make_context(false);
  Node node("destroyed", options_for(context));
  int count = 0;
  auto timer = node.create_wall_timer(2ms, [&] { ++count; });
  SingleThreadedExecutor executor(context);
  executor.add_node(node);
  ASSERT_TRUE(executor.spin_until([&] { return count >= 1; }, 2s));
  timer.reset();
  const int at_reset = count;
  executor.spin_until([] { return false; }, 30ms);
  EXPECT_EQ(count, at_reset);
}

TEST(TimerTest, SimulatedTimerFollowsTheSimulatedClockOnly) {
  auto context = testing::make_context(false);
  Node node("sim", options_for(context, true));
  ASSERT_EQ(node.clock().type(), ClockType::kSimulated);
  std::vector<Time> fired;
  auto timer = node.create_timer(100ms, [&] { fired.push_back(node.now()); });
  SingleThreadedExecutor executor(context);
  executor.add_node(node);

  // No simulated time yet: wall time passing does nothing.
  executor.spin_until([] { return false; }, 150ms);
  EXPECT_TRUE(fired.empty());

  Clock& clock = context->sim_clock();
  clock.set_time(Time(0));  // the period counts from the first time
  executor.spin_some();
  clock.set_time(Time::from_seconds(0.05));
  executor.spin_some();
  EXPECT_TRUE(fired.empty());
  clock.set_time(Time::from_seconds(0.1));
  executor.spin_some();
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0], Time::from_seconds(0.1));
  // A jump over several periods fires once; the next deadline is a period after the jump.
  clock.set_time(Time::from_seconds(0.35));
  executor.spin_some();
  ASSERT_EQ(fired.size(), 2u);
  clock.set_time(Time::from_seconds(0.44));
  executor.spin_some();
  EXPECT_EQ(fired.size(), 2u);
  clock.set_time(Time::from_seconds(0.45));
  executor.spin_some();
  EXPECT_EQ(fired.size(), 3u);
}

TEST(TimerTest, WallTimerOfASimTimeNodeRunsOnTheSteadyClock) {
  auto context = testing::make_context(false);
  Node node("sim_wall", options_for(context, true));
  int count = 0;
  auto timer = node.create_wall_timer(5ms, [&] { ++count; });
  EXPECT_EQ(timer->clock().type(), ClockType::kSteady);
  SingleThreadedExecutor executor(context);
  executor.add_node(node);
  EXPECT_TRUE(executor.spin_until([&] { return count >= 3; }, 2s));
}

TEST(TimerTest, ClockMessagesDriveSimulatedTime) {
  auto context = testing::make_context(false);
  Node sim("sim_clock_reader", options_for(context, true));
  Node source("clock_source", options_for(context));
  auto pub = source.create_publisher<rosgraph_msgs::msg::Clock>("/clock");
  std::vector<Time> fired;
  auto timer = sim.create_timer(1s, [&] { fired.push_back(sim.now()); });
  SingleThreadedExecutor executor(context);
  executor.add_node(sim);
  auto tick = [&](std::int32_t sec, std::uint32_t nsec) {
    rosgraph_msgs::msg::Clock c;
    c.clock().sec(sec);
    c.clock().nanosec(nsec);
    pub->publish(c);
    executor.spin_some();
  };
  tick(100, 0);
  EXPECT_EQ(sim.now(), Time::from_sec_nanosec(100, 0));
  tick(100, 500'000'000);
  EXPECT_TRUE(fired.empty());
  tick(101, 0);
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0], Time::from_sec_nanosec(101, 0));
}

// --------------------------------------------------------------------------------------------
// SimulationExecutor

/// A graph of two timers and a relay: A (30 ms) and B (50 ms) publish counters, C relays every
/// A message to D. Every callback records (simulated time, event).
struct SimGraph {
  explicit SimGraph(const std::shared_ptr<Context>& context)
      : a("a", options_for(context, true)),
        b("b", options_for(context, true)),
        c("c", options_for(context, true)),
        d("d", options_for(context, true)) {
    pa = a.create_publisher<Int32>("/sim/a");
    pb = b.create_publisher<Int32>("/sim/b");
    pc = c.create_publisher<Int32>("/sim/c");
    ta = a.create_timer(30ms, [this] { publish(a, *pa, "a", na++); });
    tb = b.create_timer(50ms, [this] { publish(b, *pb, "b", nb++); });
    sa = c.create_subscription<Int32>("/sim/a", QoS::default_qos().keep_all(),
                                      [this](const Int32& m) {
                                        record(c, "c<-a " + std::to_string(m.data()));
                                        Int32 out;
                                        out.data(m.data() * 10);
                                        pc->publish(out);
                                      });
    sb = c.create_subscription<Int32>(
        "/sim/b", QoS::default_qos().keep_all(),
        [this](const Int32& m) { record(c, "c<-b " + std::to_string(m.data())); });
    sd = d.create_subscription<Int32>(
        "/sim/c", QoS::default_qos().keep_all(),
        [this](const Int32& m) { record(d, "d<-c " + std::to_string(m.data())); });
  }
  void add_to(Executor& e) {
    for (Node* n : {&a, &b, &c, &d}) e.add_node(*n);
  }
  void remove_from(Executor& e) {
    for (Node* n : {&a, &b, &c, &d}) e.remove_node(*n);
  }
  void publish(Node& n, Publisher<Int32>& p, const std::string& what, int value) {
    record(n, what + " " + std::to_string(value));
    Int32 m;
    m.data(value);
    p.publish(m);
  }
  void record(Node& n, std::string event) {
    events.emplace_back(n.now().nanoseconds(), std::move(event));
  }

  Node a, b, c, d;
  std::shared_ptr<Publisher<Int32>> pa, pb, pc;
  std::shared_ptr<Timer> ta, tb;
  std::shared_ptr<Subscription<Int32>> sa, sb, sd;
  int na = 0, nb = 0;
  std::vector<std::pair<std::int64_t, std::string>> events;
};

std::vector<std::pair<std::int64_t, std::string>> run_sim_graph(Duration end) {
  auto context = testing::make_context(false);
  SimulationOptions o;
  o.end_time = end;
  SimulationExecutor executor(o, context);
  SimGraph graph(context);
  graph.add_to(executor);
  executor.spin();
  EXPECT_EQ(executor.now(), Time(end.count()));
  graph.remove_from(executor);
  return graph.events;
}

TEST(SimulationExecutorTest, TwoRunsOfTheSameGraphGiveTheIdenticalEventSequence) {
  const auto first = run_sim_graph(3s);
  const auto second = run_sim_graph(3s);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first, second);
}

TEST(SimulationExecutorTest, EventsHappenAtTheirSimulatedTimes) {
  const auto events = run_sim_graph(1005ms);
  // Oracle: A fires at k*30 ms, B at k*50 ms, up to 1 s; C and D react at the same time.
  std::vector<std::int64_t> a_times, b_times;
  for (const auto& [t, e] : events) {
    if (e.rfind("a ", 0) == 0) a_times.push_back(t);
    if (e.rfind("b ", 0) == 0) b_times.push_back(t);
  }
  ASSERT_EQ(a_times.size(), 33u);  // 30, 60, ..., 990 ms
  ASSERT_EQ(b_times.size(), 20u);  // 50, ..., 1000 ms
  for (std::size_t k = 0; k < a_times.size(); ++k) EXPECT_EQ(a_times[k], (k + 1) * 30'000'000ll);
  for (std::size_t k = 0; k < b_times.size(); ++k) EXPECT_EQ(b_times[k], (k + 1) * 50'000'000ll);
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto& [t, e] = events[i];
    if (e.rfind("a ", 0) != 0) continue;
    const int value = std::stoi(e.substr(2));
    // C receives each A message and D its relay, at the simulated time it was published.
    const auto c_event =
        std::find(events.begin(), events.end(), std::make_pair(t, "c<-a " + std::to_string(value)));
    const auto d_event = std::find(events.begin(), events.end(),
                                   std::make_pair(t, "d<-c " + std::to_string(value * 10)));
    EXPECT_NE(c_event, events.end()) << e;
    EXPECT_NE(d_event, events.end()) << e;
    EXPECT_LT(c_event, d_event);
  }
}

TEST(SimulationExecutorTest, RunUntilAdvancesExactlyToTheRequestedTime) {
  auto context = testing::make_context(false);
  SimulationOptions o;
  o.clock_publish_period = Duration(0);
  SimulationExecutor executor(o, context);
  Node node("run_until", options_for(context, true));
  int count = 0;
  auto timer = node.create_timer(100ms, [&] { ++count; });
  executor.add_node(node);
  executor.run_until(Time::from_seconds(0.25));
  EXPECT_EQ(executor.now(), Time::from_seconds(0.25));
  EXPECT_EQ(count, 2);
  executor.run_until(Time::from_seconds(1.0));
  EXPECT_EQ(count, 10);
  executor.remove_node(node);
}

TEST(SimulationExecutorTest, AsFastAsPossibleRunsFarAheadOfWallTime) {
  const auto start = std::chrono::steady_clock::now();
  const auto events = run_sim_graph(20s);
  EXPECT_GT(events.size(), 1000u);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
}

TEST(SimulationExecutorTest, RealTimeFactorPacesSimulatedTime) {
  auto context = testing::make_context(false);
  SimulationOptions o;
  o.real_time_factor = 2.0;
  o.end_time = 420ms;
  SimulationExecutor executor(o, context);
  Node node("paced", options_for(context, true));
  int count = 0;
  auto timer = node.create_timer(50ms, [&] { ++count; });
  executor.add_node(node);
  const auto start = std::chrono::steady_clock::now();
  executor.spin();
  const auto wall = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(count, 8);
  EXPECT_GE(wall, 200ms);  // 420 ms simulated at twice real time
  EXPECT_LT(wall, 2s);
  executor.remove_node(node);
}

// Paced steps only microseconds apart: the wall time often passes a step's target between the
// check and the wait. The wait must then end at once (it once waited forever).
TEST(SimulationExecutorTest, PacingNeverWaitsPastAStepsWallTarget) {
  auto context = testing::make_context(false);
  SimulationOptions o;
  o.real_time_factor = 1000.0;
  o.end_time = 2s;
  o.clock_publish_period = 1ms;
  SimulationExecutor executor(o, context);
  Node node("paced_fast", options_for(context, true));
  int count = 0;
  auto timer = node.create_timer(1ms, [&] { ++count; });
  executor.add_node(node);
  std::atomic<bool> done{false};
  std::thread spinner([&] {
    executor.spin();
    done = true;
  });
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  while (!done && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(5ms);
  const bool finished = done.load();
  if (!finished) context->shutdown();  // wakes the executor to end the test
  spinner.join();
  EXPECT_TRUE(finished) << "2 s simulated at 1000x real time did not end within 20 s";
  EXPECT_EQ(count, 2000);
  executor.remove_node(node);
}

TEST(SimulationExecutorTest, PublishesClockForOtherNodes) {
  auto context = testing::make_context(false);
  SimulationOptions o;
  o.end_time = 100ms;
  o.clock_publish_period = 10ms;
  SimulationExecutor executor(o, context);
  Node listener("clock_listener", options_for(context));
  std::vector<std::int64_t> stamps;
  auto sub = listener.create_subscription<rosgraph_msgs::msg::Clock>(
      "/clock", QoS::default_qos().keep_all(), [&](const rosgraph_msgs::msg::Clock& c) {
        stamps.push_back(
            Time::from_sec_nanosec(c.clock().sec(), c.clock().nanosec()).nanoseconds());
      });
  executor.add_node(listener);
  executor.spin();
  ASSERT_GE(stamps.size(), 9u);
  for (std::size_t i = 0; i < stamps.size(); ++i) EXPECT_EQ(stamps[i] % 10'000'000, 0) << stamps[i];
  EXPECT_TRUE(std::is_sorted(stamps.begin(), stamps.end()));
  executor.remove_node(listener);
}

// --------------------------------------------------------------------------------------------
// MultiThreadedExecutor

/// Tracks how many callbacks run at once, per node and over all nodes.
struct Concurrency {
  std::atomic<int> running{0};
  std::atomic<int> max_running{0};
  void enter() {
    const int now = ++running;
    int seen = max_running.load();
    while (now > seen && !max_running.compare_exchange_weak(seen, now)) {
    }
  }
  void leave() { --running; }
};

TEST(MultiThreadedExecutorTest, CallbacksOfOneNodeNeverOverlapButNodesRunInParallel) {
  auto context = testing::make_context(false);
  MultiThreadedExecutor executor(4, context);
  Concurrency all;
  std::vector<std::unique_ptr<Node>> nodes;
  std::vector<std::unique_ptr<Concurrency>> per_node;
  std::vector<std::shared_ptr<Timer>> timers;
  std::vector<std::shared_ptr<Subscription<Int32>>> subs;
  std::vector<std::shared_ptr<Publisher<Int32>>> pubs;
  std::atomic<int> calls{0};
  for (int n = 0; n < 2; ++n) {
    nodes.push_back(std::make_unique<Node>("mt_" + std::to_string(n), options_for(context)));
    per_node.push_back(std::make_unique<Concurrency>());
    Node& node = *nodes.back();
    Concurrency& mine = *per_node.back();
    auto body = [&all, &mine, &calls] {
      mine.enter();
      all.enter();
      std::this_thread::sleep_for(15ms);
      all.leave();
      mine.leave();
      ++calls;
    };
    // Two timers and a subscription per node, all wanting to run at the same time.
    timers.push_back(node.create_wall_timer(2ms, body));
    timers.push_back(node.create_wall_timer(3ms, body));
    const std::string topic = "/mt_" + std::to_string(n);
    subs.push_back(node.create_subscription<Int32>(topic, QoS::default_qos(),
                                                   [body](const Int32&) { body(); }));
    pubs.push_back(node.create_publisher<Int32>(topic));
    executor.add_node(node);
  }
  std::thread spinner([&] { executor.spin(); });
  std::thread feeder([&] {
    for (int i = 0; i < 20; ++i) {
      for (auto& p : pubs) p->publish(Int32());
      std::this_thread::sleep_for(5ms);
    }
  });
  const bool enough = wait_for([&] { return calls.load() >= 40; }, 10s);
  feeder.join();
  executor.cancel();
  spinner.join();
  for (auto& n : nodes) executor.remove_node(*n);
  EXPECT_TRUE(enough) << calls.load();
  EXPECT_EQ(per_node[0]->max_running.load(), 1);
  EXPECT_EQ(per_node[1]->max_running.load(), 1);
  EXPECT_EQ(all.max_running.load(), 2);
}

TEST(MultiThreadedExecutorTest, SingleThreadedExecutorRunsOneCallbackAtATime) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  Concurrency all;
  Node n1("st_1", options_for(context));
  Node n2("st_2", options_for(context));
  std::atomic<int> calls{0};
  auto body = [&] {
    all.enter();
    std::this_thread::sleep_for(5ms);
    all.leave();
    ++calls;
  };
  auto t1 = n1.create_wall_timer(1ms, body);
  auto t2 = n2.create_wall_timer(1ms, body);
  executor.add_node(n1);
  executor.add_node(n2);
  EXPECT_TRUE(executor.spin_until([&] { return calls.load() >= 20; }, 5s));
  EXPECT_EQ(all.max_running.load(), 1);
  executor.remove_node(n1);
  executor.remove_node(n2);
}

// --------------------------------------------------------------------------------------------
// spin_until / spin_once / cancel / shutdown

TEST(SpinTest, SpinUntilReturnsFalseAfterTheTimeout) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  Node node("idle", options_for(context));
  executor.add_node(node);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(executor.spin_until([] { return false; }, 200ms));
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, 200ms);
  EXPECT_LT(waited, 700ms);
  executor.remove_node(node);
}

TEST(SpinTest, SpinUntilReturnsAsSoonAsTheConditionHolds) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  Node node("prompt", options_for(context));
  std::atomic<bool> got{false};
  auto sub = node.create_subscription<Int32>("/prompt", QoS::default_qos(),
                                             [&](const Int32&) { got = true; });
  auto pub = node.create_publisher<Int32>("/prompt");
  executor.add_node(node);
  std::thread later([&] {
    std::this_thread::sleep_for(50ms);
    pub->publish(Int32());
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(executor.spin_until([&] { return got.load(); }, 5s));
  EXPECT_LT(std::chrono::steady_clock::now() - start, 1s);
  later.join();
  executor.remove_node(node);
}

TEST(SpinTest, SpinOnceWaitsForWorkUpToTheTimeout) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  Node node("once", options_for(context));
  int got = 0;
  auto sub =
      node.create_subscription<Int32>("/once", QoS::default_qos(), [&](const Int32&) { ++got; });
  auto pub = node.create_publisher<Int32>("/once");
  executor.add_node(node);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(executor.spin_once(100ms));
  EXPECT_GE(std::chrono::steady_clock::now() - start, 100ms);
  pub->publish(Int32());
  EXPECT_TRUE(executor.spin_once(1s));
  EXPECT_EQ(got, 1);
  executor.remove_node(node);
}

TEST(SpinTest, SpinSomeRunsOnlyWhatIsReady) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  Node node("some", options_for(context));
  int got = 0;
  auto sub = node.create_subscription<Int32>("/some", QoS::default_qos().keep_last(100),
                                             [&](const Int32&) { ++got; });
  auto pub = node.create_publisher<Int32>("/some");
  executor.add_node(node);
  for (int i = 0; i < 5; ++i) pub->publish(Int32());
  const auto start = std::chrono::steady_clock::now();
  executor.spin_some();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 100ms);
  EXPECT_EQ(got, 5);
  executor.remove_node(node);
}

TEST(SpinTest, CancelStopsSpinFromAnotherThread) {
  auto context = testing::make_context(false);
  for (int kind = 0; kind < 2; ++kind) {
    std::unique_ptr<Executor> executor;
    if (kind == 0) {
      executor = std::make_unique<SingleThreadedExecutor>(context);
    } else {
      executor = std::make_unique<MultiThreadedExecutor>(3, context);
    }
    Node node("cancel_" + std::to_string(kind), options_for(context));
    executor->add_node(node);
    std::atomic<bool> returned{false};
    std::thread spinner([&] {
      executor->spin();
      returned = true;
    });
    std::this_thread::sleep_for(50ms);
    EXPECT_FALSE(returned.load());
    executor->cancel();
    EXPECT_TRUE(wait_for([&] { return returned.load(); }, 2000ms)) << "executor kind " << kind;
    spinner.join();
    executor->remove_node(node);
  }
}

TEST(SpinTest, ContextShutdownStopsEveryExecutor) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor single(context);
  MultiThreadedExecutor multi(2, context);
  Node a("shut_a", options_for(context));
  Node b("shut_b", options_for(context));
  single.add_node(a);
  multi.add_node(b);
  std::atomic<int> returned{0};
  std::thread t1([&] {
    single.spin();
    ++returned;
  });
  std::thread t2([&] {
    multi.spin();
    ++returned;
  });
  bool shutdown_callback = false;
  context->on_shutdown([&] { shutdown_callback = true; });
  std::this_thread::sleep_for(50ms);
  context->shutdown();
  EXPECT_TRUE(wait_for([&] { return returned.load() == 2; }, 2000ms));
  t1.join();
  t2.join();
  EXPECT_TRUE(shutdown_callback);
  EXPECT_FALSE(context->ok());
  single.remove_node(a);
  multi.remove_node(b);
}

// --------------------------------------------------------------------------------------------
// Removing nodes while spinning

TEST(NodeRemovalTest, RemovedNodeGetsNoMoreCallbacksWhileTheOthersContinue) {
  auto context = testing::make_context(false);
  MultiThreadedExecutor executor(2, context);
  auto leaving = std::make_unique<Node>("leaving", options_for(context));
  Node staying("staying", options_for(context));
  std::atomic<int> left_calls{0}, stay_calls{0};
  auto t1 = leaving->create_wall_timer(2ms, [&] { ++left_calls; });
  auto t2 = staying.create_wall_timer(2ms, [&] { ++stay_calls; });
  executor.add_node(*leaving);
  executor.add_node(staying);
  std::thread spinner([&] { executor.spin(); });
  ASSERT_TRUE(wait_for([&] { return left_calls.load() >= 5 && stay_calls.load() >= 5; }, 5000ms));
  executor.remove_node(*leaving);
  const int at_removal = left_calls.load();
  // Destroying the node (and its timer) while the executor runs is safe once it is removed.
  t1.reset();
  leaving.reset();
  const int stay_before = stay_calls.load();
  const bool others_continue =
      wait_for([&] { return stay_calls.load() >= stay_before + 10; }, 5000ms);
  executor.cancel();
  spinner.join();
  executor.remove_node(staying);
  EXPECT_EQ(left_calls.load(), at_removal);
  EXPECT_TRUE(others_continue);
}

TEST(NodeRemovalTest, RemoveNodeWaitsForTheCallbackThatIsRunning) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  Node node("slow", options_for(context));
  std::atomic<bool> inside{false};
  std::atomic<bool> entered{false};
  auto timer = node.create_wall_timer(1ms, [&] {
    inside = true;
    entered = true;
    std::this_thread::sleep_for(100ms);
    inside = false;
  });
  executor.add_node(node);
  std::thread spinner([&] { executor.spin(); });
  ASSERT_TRUE(wait_for([&] { return entered.load(); }, 5000ms));
  executor.remove_node(node);
  EXPECT_FALSE(inside.load());  // remove_node returned only after the callback finished
  executor.cancel();
  spinner.join();
}

TEST(NodeRemovalTest, NoCallbackRunsAfterRemoveNodeReturnsEvenUnderContention) {
  // Nodes come and go while four threads spin: once remove_node has returned, the node may be
  // destroyed, so no thread may still run (or look at) it.
  auto context = testing::make_context(false);
  MultiThreadedExecutor executor(4, context);
  Node busy("busy", options_for(context));
  auto busy_timer = busy.create_wall_timer(Duration(1000), [] {});
  executor.add_node(busy);
  std::thread spinner([&] { executor.spin(); });
  std::atomic<int> late_calls{0};
  for (int i = 0; i < 200; ++i) {
    auto node = std::make_unique<Node>("transient_" + std::to_string(i), options_for(context));
    auto removed = std::make_shared<std::atomic<bool>>(false);
    auto called = std::make_shared<std::atomic<bool>>(false);
    auto timer = node->create_wall_timer(Duration(1000), [removed, called, &late_calls] {
      called->store(true);
      if (removed->load()) ++late_calls;
    });
    executor.add_node(*node);
    ASSERT_TRUE(wait_for([&] { return called->load(); }, 5000ms)) << "iteration " << i;
    executor.remove_node(*node);
    removed->store(true);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    timer.reset();
    node.reset();
  }
  executor.cancel();
  spinner.join();
  executor.remove_node(busy);
  EXPECT_EQ(late_calls.load(), 0);
}

TEST(NodeRemovalTest, NodeRemovedFromAnotherNodesCallbackGetsNoFurtherCallbacks) {
  // What a container does when it unloads a component from its unload service: the node is
  // removed (and then destroyed) from within a callback of the same executor.
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  Node remover("remover", options_for(context));
  Node removed("removed", options_for(context));
  bool is_removed = false;
  int late_calls = 0;
  int calls = 0;
  auto victim_timer = removed.create_wall_timer(Duration(1), [&] {
    ++calls;
    if (is_removed) ++late_calls;
  });
  auto remover_timer = remover.create_wall_timer(Duration(1), [&] {
    if (calls < 3 || is_removed) return;
    executor.remove_node(removed);
    is_removed = true;
  });
  executor.add_node(remover);  // the remover comes first in the executor's order
  executor.add_node(removed);
  ASSERT_TRUE(executor.spin_until([&] { return is_removed; }, 5s));
  executor.spin_until([] { return false; }, 20ms);
  EXPECT_EQ(late_calls, 0);
  executor.remove_node(remover);
}

TEST(NodeRemovalTest, NodeCanBeAddedBackAfterRemoval) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  Node node("again", options_for(context));
  std::atomic<int> calls{0};
  auto timer = node.create_wall_timer(2ms, [&] { ++calls; });
  executor.add_node(node);
  ASSERT_TRUE(executor.spin_until([&] { return calls.load() >= 2; }, 2s));
  executor.remove_node(node);
  const int removed_at = calls.load();
  executor.spin_until([] { return false; }, 30ms);
  EXPECT_EQ(calls.load(), removed_at);
  executor.add_node(node);
  EXPECT_TRUE(executor.spin_until([&] { return calls.load() >= removed_at + 2; }, 2s));
  executor.remove_node(node);
}

}  // namespace
}  // namespace vantage
