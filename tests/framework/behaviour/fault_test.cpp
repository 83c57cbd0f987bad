// A callback that throws leaves the container alive: in-process with every executor, and in a
// `vantage run` container whose other components keep running while the error is logged with
// the failing component's name.

#include <atomic>
#include <mutex>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vantage/executor.hpp>
#include <vantage/node.hpp>

#include "child_process.hpp"
#include "test_support.hpp"
#include <rcl_interfaces/srv/get_parameters.hpp>
#include <std_msgs/msg/int32.hpp>
#include <std_msgs/msg/string.hpp>

namespace vantage {
namespace {

using std_msgs::msg::String;
using testing::ChildProcess;
using ::testing::HasSubstr;
using testing::TempDir;
using testing::unique_name;
using testing::unique_topic;
using testing::wait_for;

NodeOptions options_for(const std::shared_ptr<Context>& context) {
  NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  return o;
}

// --------------------------------------------------------------------------------------------
// In-process

template <typename E>
void callbacks_keep_running_after_throws(E& executor, const std::shared_ptr<Context>& context) {
  Node faulty("faulty", options_for(context));
  Node healthy("healthy", options_for(context));
  std::atomic<int> faulty_ticks{0}, healthy_ticks{0}, received{0};
  auto t1 = faulty.create_wall_timer(std::chrono::milliseconds(5), [&] {
    ++faulty_ticks;
    throw std::runtime_error("timer failure");
  });
  auto t2 = faulty.create_wall_timer(std::chrono::milliseconds(7), [&] {
    ++faulty_ticks;
    throw 7;  // not a std::exception
  });
  auto sub =
      faulty.create_subscription<String>("/fault_input", QoS::default_qos(), [&](const String&) {
        ++received;
        throw std::logic_error("subscription failure");
      });
  auto pub = healthy.create_publisher<String>("/fault_input");
  auto t3 = healthy.create_wall_timer(std::chrono::milliseconds(5), [&] {
    ++healthy_ticks;
    pub->publish(String());
  });
  executor.add_node(faulty);
  executor.add_node(healthy);
  EXPECT_TRUE(executor.spin_until(
      [&] {
        return faulty_ticks.load() >= 20 && healthy_ticks.load() >= 10 && received.load() >= 10;
      },
      std::chrono::seconds(10)));
  executor.remove_node(faulty);
  executor.remove_node(healthy);
}

TEST(CallbackFaultTest, SingleThreadedExecutorKeepsRunningAfterThrowingCallbacks) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  callbacks_keep_running_after_throws(executor, context);
}

TEST(CallbackFaultTest, MultiThreadedExecutorKeepsRunningAfterThrowingCallbacks) {
  auto context = testing::make_context(false);
  MultiThreadedExecutor executor(3, context);
  Node faulty("faulty", options_for(context));
  Node healthy("healthy", options_for(context));
  std::atomic<int> faulty_ticks{0}, healthy_ticks{0};
  auto t1 = faulty.create_wall_timer(std::chrono::milliseconds(3), [&] {
    ++faulty_ticks;
    throw std::runtime_error("timer failure");
  });
  auto t2 = healthy.create_wall_timer(std::chrono::milliseconds(3), [&] { ++healthy_ticks; });
  executor.add_node(faulty);
  executor.add_node(healthy);
  std::thread spinner([&] { executor.spin(); });
  const bool ok = wait_for([&] { return faulty_ticks.load() >= 30 && healthy_ticks.load() >= 30; },
                           std::chrono::seconds(10));
  executor.cancel();
  spinner.join();
  EXPECT_TRUE(ok) << faulty_ticks.load() << " " << healthy_ticks.load();
  executor.remove_node(faulty);
  executor.remove_node(healthy);
}

TEST(CallbackFaultTest, ThrowingServiceHandlerDoesNotStopTheExecutor) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  Node node("service_fault", options_for(context));
  std::atomic<int> ticks{0};
  auto timer = node.create_wall_timer(std::chrono::milliseconds(5), [&] { ++ticks; });
  executor.add_node(node);
  // A service whose handler throws: the request goes unanswered, the executor carries on.
  Node server("thrower", options_for(context));
  using Get = rcl_interfaces::srv::GetParameters;
  auto srv = server.create_service<Get>("/fault_service", [](const Get::Request&, Get::Response&) {
    throw std::runtime_error("handler failure");
  });
  auto client = node.create_client<Get>("/fault_service");
  executor.add_node(server);
  int answers = 0;
  ASSERT_TRUE(client->async_send_request(Get::Request(),
                                         [&](std::shared_ptr<const Get::Response>) { ++answers; }));
  EXPECT_TRUE(executor.spin_until([&] { return ticks.load() >= 10; }, std::chrono::seconds(5)));
  EXPECT_EQ(answers, 0);  // the failed request gets no reply
  executor.remove_node(server);
  executor.remove_node(node);
}

// --------------------------------------------------------------------------------------------
// In a `vantage run` container

/// Collects messages of one type on one topic in this test process.
template <typename M>
class Collector {
 public:
  Collector(Node& node, const std::string& topic) {
    sub_ = node.create_subscription<M>(topic, QoS::default_qos(), [this](const M& m) {
      std::lock_guard lock(mutex_);
      messages_.push_back(m);
    });
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return messages_.size();
  }
  std::vector<M> messages() const {
    std::lock_guard lock(mutex_);
    return messages_;
  }
  std::size_t publishers() const { return sub_->publisher_count(); }

 private:
  std::shared_ptr<Subscription<M>> sub_;
  mutable std::mutex mutex_;
  std::vector<M> messages_;
};

TEST(ContainerFaultTest, ThrowingComponentsAreLoggedByNameAndTheOthersKeepRunning) {
  const std::string chatter = unique_topic("chatter");
  const std::string ticks = unique_topic("ticks");
  const std::string input = unique_topic("input");
  const std::string seen = unique_topic("seen");
  const std::string timer_node = unique_name("thrower");
  const std::string sub_node = unique_name("sub_thrower");
  const std::string talker_node = unique_name("talker");
  TempDir dir;
  const auto path =
      dir.write("faults.yaml", "container: {name: " + unique_name("faults") +
                                   "}\n"
                                   "components:\n"
                                   "  - class: vantage::behaviour::ThrowingTimer\n"
                                   "    name: " +
                                   timer_node +
                                   "\n"
                                   "    parameters: {period_s: 0.02}\n"
                                   "    remappings: {ticks: " +
                                   ticks +
                                   "}\n"
                                   "  - class: vantage::behaviour::ThrowingSubscriber\n"
                                   "    name: " +
                                   sub_node +
                                   "\n"
                                   "    remappings: {input: " +
                                   input + ", seen: " + seen +
                                   "}\n"
                                   "  - class: vantage::demo::Talker\n"
                                   "    name: " +
                                   talker_node +
                                   "\n"
                                   "    parameters: {period_s: 0.05}\n"
                                   "    remappings: {chatter: " +
                                   chatter + "}\n");

  auto context = testing::make_context();
  Node probe("fault_probe", options_for(context));
  Collector<String> talk(probe, chatter);
  Collector<std_msgs::msg::Int32> tick(probe, ticks);
  Collector<String> echoed(probe, seen);
  auto pub = probe.create_publisher<String>(input);
  SingleThreadedExecutor executor(context);
  executor.add_node(probe);
  std::thread spinner([&] { executor.spin(); });
  struct Stop {
    SingleThreadedExecutor& e;
    std::thread& t;
    ~Stop() {
      e.cancel();
      t.join();
    }
  } stop{executor, spinner};

  ChildProcess run({testing::vantage_cli(), "run", path.string()});
  // The timer throws on every tick and keeps ticking; the talker is not disturbed.
  ASSERT_TRUE(
      wait_for([&] { return tick.size() >= 10 && talk.size() >= 3; }, std::chrono::seconds(15)))
      << run.output();
  ASSERT_TRUE(wait_for([&] { return pub->subscription_count() > 0; })) << run.output();
  // The subscriber throws a std::exception, then a non-standard one, and still takes the next.
  for (const char* text : {"first", "int", "third"}) {
    String m;
    m.data(text);
    pub->publish(m);
  }
  ASSERT_TRUE(wait_for([&] { return echoed.size() >= 3; }, std::chrono::seconds(10)))
      << run.output();
  const auto echoes = echoed.messages();
  EXPECT_EQ(echoes[0].data(), "first");
  EXPECT_EQ(echoes[1].data(), "int");
  EXPECT_EQ(echoes[2].data(), "third");

  const std::size_t talk_before = talk.size();
  const std::size_t ticks_before = tick.size();
  ASSERT_TRUE(
      wait_for([&] { return talk.size() >= talk_before + 3 && tick.size() >= ticks_before + 5; },
               std::chrono::seconds(10)))
      << run.output();
  EXPECT_TRUE(run.running()) << run.output();

  // Tick numbers arrive in order without gaps: the throwing timer was never skipped or stopped
  // (the first ones may have gone out before this process was discovered).
  const auto tick_messages = tick.messages();
  for (std::size_t i = 1; i < tick_messages.size(); ++i) {
    ASSERT_EQ(tick_messages[i].data(), tick_messages[i - 1].data() + 1) << "at " << i;
  }

  // Each error line names the failing component ("[<node>]: ... callback threw ...").
  const std::string err = run.err();
  auto logged = [](const std::string& node, const std::string& what) {
    return ::testing::ContainsRegex("\\[ERROR\\] \\[[0-9.]+\\] \\[" + node +
                                    "\\]: [a-z/]+ callback threw" + what);
  };
  EXPECT_THAT(err, logged(timer_node, ": deliberate failure in timer tick 1\n"));
  EXPECT_THAT(err, logged(sub_node, ": deliberate failure on message 'first'"));
  EXPECT_THAT(err, logged(sub_node, " a non-standard exception"));
  EXPECT_THAT(err, logged(sub_node, ": deliberate failure on message 'third'"));
  EXPECT_THAT(err, ::testing::Not(HasSubstr("[" + talker_node + "]")));

  run.stop();
  EXPECT_FALSE(run.had_to_be_killed());
  EXPECT_EQ(run.exit_code(), 0) << run.output();
}

}  // namespace
}  // namespace vantage
