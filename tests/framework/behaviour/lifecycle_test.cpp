// Managed (lifecycle) nodes: transitions and their callbacks, invalid transitions, failure and
// error paths, transition events, LifecyclePublisher, the ~/change_state and ~/get_state
// services in-process and from another participant, and a managed component in a container.

#include <atomic>
#include <mutex>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vantage/container.hpp>
#include <vantage/executor.hpp>
#include <vantage/lifecycle_node.hpp>

#include "child_process.hpp"
#include "test_support.hpp"
#include <lifecycle_msgs/msg/transition_event.hpp>
#include <lifecycle_msgs/srv/change_state.hpp>
#include <lifecycle_msgs/srv/get_state.hpp>
#include <std_msgs/msg/string.hpp>

namespace vantage {
namespace {

using std_msgs::msg::String;
using ::testing::ElementsAre;
using testing::wait_for;
using S = LifecycleState;
using T = LifecycleTransition;

NodeOptions options_for(const std::shared_ptr<Context>& context, const std::string& ns = "/") {
  NodeOptions o;
  o.context = context;
  o.node_namespace = ns;
  o.start_parameter_services = false;
  return o;
}

/// Records its callbacks; each returns what the test sets (or throws).
class Recorder : public LifecycleNode {
 public:
  Recorder(const std::string& name, const NodeOptions& options) : LifecycleNode(name, options) {}

  std::vector<std::string> calls;
  std::map<std::string, CallbackReturn> results;
  std::string throw_in;

 protected:
  CallbackReturn on_configure() override { return call("configure"); }
  CallbackReturn on_activate() override { return call("activate"); }
  CallbackReturn on_deactivate() override { return call("deactivate"); }
  CallbackReturn on_cleanup() override { return call("cleanup"); }
  CallbackReturn on_shutdown() override { return call("shutdown"); }
  CallbackReturn on_error() override { return call("error"); }

 private:
  CallbackReturn call(const std::string& what) {
    calls.push_back(what + "@" + std::string(to_string(state())));
    if (throw_in == what) throw std::runtime_error("deliberate " + what + " failure");
    auto it = results.find(what);
    return it == results.end() ? CallbackReturn::kSuccess : it->second;
  }
};

TEST(LifecycleTest, FullCycleRunsEachCallbackInItsTransitionState) {
  auto context = testing::make_context(false);
  Recorder node("full", options_for(context));
  EXPECT_EQ(node.state(), S::kUnconfigured);
  EXPECT_EQ(node.configure(), S::kInactive);
  EXPECT_EQ(node.activate(), S::kActive);
  EXPECT_TRUE(node.is_active());
  EXPECT_EQ(node.deactivate(), S::kInactive);
  EXPECT_EQ(node.cleanup(), S::kUnconfigured);
  EXPECT_EQ(node.configure(), S::kInactive);
  EXPECT_EQ(node.shutdown(), S::kFinalized);
  EXPECT_THAT(node.calls,
              ElementsAre("configure@configuring", "activate@activating", "deactivate@deactivating",
                          "cleanup@cleaningup", "configure@configuring", "shutdown@shuttingdown"));
}

TEST(LifecycleTest, ShutdownWorksFromEveryPrimaryState) {
  auto context = testing::make_context(false);
  Recorder a("from_unconfigured", options_for(context));
  EXPECT_EQ(a.shutdown(), S::kFinalized);
  Recorder b("from_inactive", options_for(context));
  ASSERT_TRUE(b.configure());
  EXPECT_EQ(b.shutdown(), S::kFinalized);
  Recorder c("from_active", options_for(context));
  ASSERT_TRUE(c.configure());
  ASSERT_TRUE(c.activate());
  EXPECT_EQ(c.trigger(T::kActiveShutdown), S::kFinalized);
}

TEST(LifecycleTest, InvalidTransitionsAreRejectedWithoutRunningCallbacks) {
  auto context = testing::make_context(false);
  Recorder node("invalid", options_for(context));
  for (T t :
       {T::kActivate, T::kDeactivate, T::kCleanup, T::kInactiveShutdown, T::kActiveShutdown}) {
    auto r = node.trigger(t);
    ASSERT_FALSE(r.has_value()) << to_string(t);
    EXPECT_EQ(r.error().code, LifecycleError::kInvalidTransition);
    EXPECT_THAT(r.error().message,
                ::testing::HasSubstr("/invalid: cannot " + std::string(to_string(t)) +
                                     " from state unconfigured"));
    EXPECT_EQ(node.state(), S::kUnconfigured);
  }
  ASSERT_TRUE(node.configure());
  EXPECT_FALSE(node.configure().has_value());
  EXPECT_FALSE(node.deactivate().has_value());
  EXPECT_EQ(node.state(), S::kInactive);
  ASSERT_TRUE(node.shutdown());
  for (T t : {T::kConfigure, T::kActivate, T::kCleanup, T::kUnconfiguredShutdown}) {
    EXPECT_FALSE(node.trigger(t).has_value());
  }
  EXPECT_FALSE(node.shutdown().has_value());
  EXPECT_EQ(node.state(), S::kFinalized);
  EXPECT_THAT(node.calls, ElementsAre("configure@configuring", "shutdown@shuttingdown"));
}

TEST(LifecycleTest, FailureLeavesTheNodeWhereItWas) {
  auto context = testing::make_context(false);
  Recorder node("failing", options_for(context));
  node.results["configure"] = CallbackReturn::kFailure;
  auto r = node.configure();
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, LifecycleError::kCallbackFailed);
  EXPECT_EQ(node.state(), S::kUnconfigured);
  node.results.erase("configure");
  ASSERT_TRUE(node.configure());
  node.results["activate"] = CallbackReturn::kFailure;
  EXPECT_FALSE(node.activate().has_value());
  EXPECT_EQ(node.state(), S::kInactive);
  EXPECT_THAT(node.calls,
              ElementsAre("configure@configuring", "configure@configuring", "activate@activating"));
}

TEST(LifecycleTest, ErrorGoesThroughOnErrorBackToUnconfigured) {
  auto context = testing::make_context(false);
  Recorder node("erroring", options_for(context));
  ASSERT_TRUE(node.configure());
  node.results["activate"] = CallbackReturn::kError;
  auto r = node.activate();
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, LifecycleError::kCallbackError);
  EXPECT_EQ(node.state(), S::kUnconfigured);
  EXPECT_THAT(node.calls,
              ElementsAre("configure@configuring", "activate@activating", "error@errorprocessing"));
}

TEST(LifecycleTest, ErrorWithAFailingOnErrorFinalizes) {
  auto context = testing::make_context(false);
  Recorder node("fatal", options_for(context));
  node.results["configure"] = CallbackReturn::kError;
  node.results["error"] = CallbackReturn::kFailure;
  EXPECT_FALSE(node.configure().has_value());
  EXPECT_EQ(node.state(), S::kFinalized);
}

TEST(LifecycleTest, ExceptionInACallbackIsAnError) {
  auto context = testing::make_context(false);
  Recorder node("throwing", options_for(context));
  ASSERT_TRUE(node.configure());
  ASSERT_TRUE(node.activate());
  node.throw_in = "deactivate";
  auto r = node.deactivate();
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, LifecycleError::kCallbackError);
  EXPECT_EQ(node.state(), S::kUnconfigured);
  EXPECT_EQ(node.calls.back(), "error@errorprocessing");
  // An exception in on_error finalizes.
  Recorder fatal("throwing_twice", options_for(context));
  fatal.throw_in = "error";
  fatal.results["configure"] = CallbackReturn::kError;
  EXPECT_FALSE(fatal.configure().has_value());
  EXPECT_EQ(fatal.state(), S::kFinalized);
}

TEST(LifecycleTest, TransitionEventsAreTheLifecycleMsgsIds) {
  auto context = testing::make_context(false);
  Recorder node("evented", options_for(context));
  Node watcher("watcher", options_for(context));
  std::vector<std::tuple<int, int, int>> events;  // transition, start, goal
  auto sub = watcher.create_subscription<lifecycle_msgs::msg::TransitionEvent>(
      "/evented/transition_event", QoS::default_qos().keep_all(),
      [&](const lifecycle_msgs::msg::TransitionEvent& e) {
        events.emplace_back(e.transition().id(), e.start_state().id(), e.goal_state().id());
        EXPECT_EQ(e.transition().label(),
                  std::string(to_string(static_cast<T>(e.transition().id()))));
      });
  ASSERT_TRUE(node.configure());
  ASSERT_TRUE(node.activate());
  node.results["deactivate"] = CallbackReturn::kFailure;
  EXPECT_FALSE(node.deactivate().has_value());
  EXPECT_FALSE(node.cleanup().has_value());  // invalid: no event
  SingleThreadedExecutor executor(context);
  executor.add_node(watcher);
  executor.spin_some();
  // lifecycle_msgs: configure 1, activate 3, deactivate 4; unconfigured 1, inactive 2, active 3.
  EXPECT_THAT(events, ElementsAre(std::make_tuple(1, 1, 2), std::make_tuple(3, 2, 3),
                                  std::make_tuple(4, 3, 3)));
  executor.remove_node(watcher);
}

TEST(LifecyclePublisherTest, PublishesOnlyWhileActive) {
  auto context = testing::make_context(false);
  LifecycleNode node("managed", options_for(context));
  LifecyclePublisher<String> pub(node, node.create_publisher<String>("/managed_out"));
  Node listener("managed_listener", options_for(context));
  std::vector<std::string> got;
  auto sub =
      listener.create_subscription<String>("/managed_out", QoS::default_qos().keep_all(),
                                           [&](const String& m) { got.push_back(m.data()); });
  SingleThreadedExecutor executor(context);
  executor.add_node(listener);
  auto say = [&](const std::string& text) {
    String m;
    m.data(text);
    pub.publish(m);
    executor.spin_some();
  };
  say("unconfigured");
  ASSERT_TRUE(node.configure());
  say("inactive");
  ASSERT_TRUE(node.activate());
  say("active 1");
  say("active 2");
  ASSERT_TRUE(node.deactivate());
  say("deactivated");
  ASSERT_TRUE(node.activate());
  say("active again");
  ASSERT_TRUE(node.shutdown());
  say("finalized");
  EXPECT_THAT(got, ElementsAre("active 1", "active 2", "active again"));
  EXPECT_EQ(pub.publisher().published_count(), 3u);
  executor.remove_node(listener);
}

// --------------------------------------------------------------------------------------------
// ~/change_state and ~/get_state

using ChangeState = lifecycle_msgs::srv::ChangeState;
using GetState = lifecycle_msgs::srv::GetState;

/// Calls the lifecycle services of `target` from `client_node`, spinning `executor`.
class LifecycleRemote {
 public:
  LifecycleRemote(Node& client_node, Executor& executor, const std::string& target)
      : executor_(executor),
        change_(client_node.create_client<ChangeState>(target + "/change_state")),
        get_(client_node.create_client<GetState>(target + "/get_state")) {}

  bool ready(Duration timeout) {
    return executor_.spin_until(
        [&] { return change_->service_is_ready() && get_->service_is_ready(); }, timeout);
  }
  std::optional<bool> change(std::uint8_t transition) {
    ChangeState::Request req;
    req.transition().id(transition);
    std::shared_ptr<const ChangeState::Response> resp;
    if (!change_->async_send_request(
            req, [&](std::shared_ptr<const ChangeState::Response> r) { resp = r; })) {
      return std::nullopt;
    }
    if (!executor_.spin_until([&] { return resp != nullptr; }, std::chrono::seconds(5)))
      return std::nullopt;
    return resp->success();
  }
  std::optional<std::pair<int, std::string>> get() {
    std::shared_ptr<const GetState::Response> resp;
    if (!get_->async_send_request(GetState::Request(),
                                  [&](std::shared_ptr<const GetState::Response> r) { resp = r; })) {
      return std::nullopt;
    }
    if (!executor_.spin_until([&] { return resp != nullptr; }, std::chrono::seconds(5)))
      return std::nullopt;
    return std::make_pair(static_cast<int>(resp->current_state().id()),
                          resp->current_state().label());
  }

 private:
  Executor& executor_;
  std::shared_ptr<Client<ChangeState>> change_;
  std::shared_ptr<Client<GetState>> get_;
};

void drive_through_services(LifecycleRemote& remote, LifecycleNode& node) {
  ASSERT_TRUE(remote.ready(std::chrono::seconds(10)));
  EXPECT_EQ(remote.get(), std::make_pair(1, std::string("unconfigured")));
  EXPECT_EQ(remote.change(1), true);  // configure
  EXPECT_EQ(node.state(), S::kInactive);
  EXPECT_EQ(remote.change(4), false);  // deactivate from inactive: invalid
  EXPECT_EQ(remote.change(3), true);   // activate
  EXPECT_EQ(remote.get(), std::make_pair(3, std::string("active")));
  EXPECT_EQ(remote.change(0), false);   // create: not a transition a node can be asked for
  EXPECT_EQ(remote.change(99), false);  // no such transition
  EXPECT_EQ(remote.change(7), true);    // active shutdown
  EXPECT_EQ(remote.get(), std::make_pair(4, std::string("finalized")));
}

TEST(LifecycleServiceTest, ChangeAndGetStateInProcess) {
  auto context = testing::make_context(false);
  LifecycleNode node("served", options_for(context, "/robot"));
  Node client("lifecycle_client", options_for(context));
  SingleThreadedExecutor executor(context);
  executor.add_node(node);
  executor.add_node(client);
  LifecycleRemote remote(client, executor, "/robot/served");
  drive_through_services(remote, node);
  executor.remove_node(node);
  executor.remove_node(client);
}

TEST(LifecycleServiceTest, ChangeAndGetStateFromAnotherParticipant) {
  auto server_context = testing::make_context();
  auto client_context = testing::make_context();
  const std::string name = testing::unique_name("served");
  LifecycleNode node(name, options_for(server_context));
  SingleThreadedExecutor server_executor(server_context);
  server_executor.add_node(node);
  std::thread server_spinner([&] { server_executor.spin(); });
  Node client("lifecycle_client", options_for(client_context));
  SingleThreadedExecutor executor(client_context);
  executor.add_node(client);
  {
    LifecycleRemote remote(client, executor, "/" + name);
    drive_through_services(remote, node);
  }
  server_executor.cancel();
  server_spinner.join();
  server_executor.remove_node(node);
  executor.remove_node(client);
}

// --------------------------------------------------------------------------------------------
// A managed component in a container

class Counter {
 public:
  Counter(Node& node, const std::string& topic) {
    sub_ = node.create_subscription<String>(topic, QoS::default_qos(),
                                            [this](const String&) { ++count_; });
  }
  int count() const { return count_.load(); }

 private:
  std::shared_ptr<Subscription<String>> sub_;
  std::atomic<int> count_{0};
};

TEST(ManagedComponentTest, ContainerWithoutAutostartWaitsForChangeStateFromAnotherProcess) {
  testing::TempDir dir;
  const std::string name = testing::unique_name("managed");
  const std::string topic = testing::unique_topic("chatter");
  const auto path =
      dir.write("managed.yaml", "container: {name: " + testing::unique_name("lifecycle") +
                                    "}\n"
                                    "components:\n"
                                    "  - class: vantage::behaviour::ManagedTalker\n"
                                    "    name: " +
                                    name +
                                    "\n"
                                    "    autostart: false\n"
                                    "    parameters: {period_s: 0.02}\n"
                                    "    remappings: {chatter: " +
                                    topic + "}\n");
  testing::ChildProcess run({testing::vantage_cli(), "run", path.string()});

  auto context = testing::make_context();
  Node client("managed_probe", options_for(context));
  Counter counter(client, topic);
  SingleThreadedExecutor executor(context);
  executor.add_node(client);
  LifecycleRemote remote(client, executor, "/" + name);
  ASSERT_TRUE(remote.ready(std::chrono::seconds(10))) << run.output();
  EXPECT_EQ(remote.get(), std::make_pair(1, std::string("unconfigured")));
  EXPECT_EQ(remote.change(1), true);
  executor.spin_until([] { return false; }, std::chrono::milliseconds(300));
  EXPECT_EQ(counter.count(), 0);  // inactive: the timer runs, the publisher drops
  EXPECT_EQ(remote.change(3), true);
  EXPECT_TRUE(executor.spin_until([&] { return counter.count() >= 5; }, std::chrono::seconds(10)))
      << run.output();
  EXPECT_EQ(remote.change(4), true);
  executor.spin_until([] { return false; }, std::chrono::milliseconds(300));
  const int after_deactivate = counter.count();
  executor.spin_until([] { return false; }, std::chrono::milliseconds(300));
  EXPECT_EQ(counter.count(), after_deactivate);
  EXPECT_TRUE(run.running()) << run.output();
  executor.remove_node(client);
}

TEST(ManagedComponentTest, ContainerAutostartActivatesTheComponent) {
  auto context = testing::make_context(false);
  SingleThreadedExecutor executor(context);
  ComponentLoader loader({testing::test_plugin_dir()});
  ComponentContainer container("lifecycle_container", context, executor, loader);
  ComponentSpec spec;
  spec.class_name = "vantage::behaviour::ManagedTalker";
  spec.name = "auto_talker";
  auto loaded = container.load(spec);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  auto* node = dynamic_cast<LifecycleNode*>(container.find(loaded->id));
  ASSERT_NE(node, nullptr);
  EXPECT_EQ(node->state(), S::kActive);
  Node listener("auto_listener", options_for(context));
  Counter counter(listener, "/chatter");
  executor.add_node(listener);
  EXPECT_TRUE(executor.spin_until([&] { return counter.count() >= 3; }, std::chrono::seconds(5)));
  // Unloading shuts the managed node down (through on_shutdown) before destroying it.
  ASSERT_TRUE(container.unload(loaded->id));
  EXPECT_EQ(container.find(loaded->id), nullptr);
  executor.remove_node(listener);
}

}  // namespace
}  // namespace vantage
