#include <atomic>
#include <thread>

#include <gtest/gtest.h>
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <sensor_msgs/msg/image.hpp>
#include <std_msgs/msg/string.hpp>

#include <vantage/executor.hpp>
#include <vantage/node.hpp>

#include "test_support.hpp"

namespace vantage {
namespace {

using std_msgs::msg::String;
using testing::make_context;
using testing::unique_topic;
using testing::wait_for;

NodeOptions options_for(const std::shared_ptr<Context>& context) { return testing::node_options(context); }

TEST(InProcessTest, SubscriberReceivesThePublishedObjectWithoutCopy) {
  auto context = make_context(false);
  Node node("zero_copy", options_for(context));
  std::shared_ptr<const String> received;
  auto sub = node.create_subscription<String>(
      "/chatter", QoS::default_qos(), [&](std::shared_ptr<const String> m) { received = m; });
  auto pub = node.create_publisher<String>("/chatter");
  auto message = std::make_shared<String>();
  message->data("hello");
  const String* address = message.get();
  pub->publish(std::shared_ptr<const String>(message));
  SingleThreadedExecutor executor(context);
  executor.add_node(node);
  executor.spin_some();
  ASSERT_NE(received, nullptr);
  EXPECT_EQ(received.get(), address);
  EXPECT_EQ(received->data(), "hello");
}

TEST(InProcessTest, KeepLastDropsTheOldestWhenTheQueueIsFull) {
  auto context = make_context(false);
  Node node("depth", options_for(context));
  std::vector<std::string> received;
  auto sub = node.create_subscription<String>("/q", QoS::default_qos().keep_last(3),
                                              [&](const String& m) { received.push_back(m.data()); });
  auto pub = node.create_publisher<String>("/q");
  for (int i = 0; i < 5; ++i) {
    String m;
    m.data(std::to_string(i));
    pub->publish(m);
  }
  SingleThreadedExecutor executor(context);
  executor.add_node(node);
  executor.spin_some();
  EXPECT_EQ(received, (std::vector<std::string>{"2", "3", "4"}));
  EXPECT_EQ(sub->dropped_count(), 2u);
}

TEST(InProcessTest, LateSubscriberToTransientLocalGetsTheLastSample) {
  auto context = make_context(false);
  Node node("latched", options_for(context));
  auto pub = node.create_publisher<nav_msgs::msg::OccupancyGrid>("/map", QoS::latched());
  for (std::uint32_t w : {10u, 20u}) {
    nav_msgs::msg::OccupancyGrid g;
    g.info().width(w);
    pub->publish(g);
  }
  std::vector<std::uint32_t> widths;
  auto sub = node.create_subscription<nav_msgs::msg::OccupancyGrid>(
      "/map", QoS::latched(), [&](const nav_msgs::msg::OccupancyGrid& g) { widths.push_back(g.info().width()); });
  SingleThreadedExecutor executor(context);
  executor.add_node(node);
  executor.spin_some();
  EXPECT_EQ(widths, (std::vector<std::uint32_t>{20u}));
}

TEST(InProcessTest, BestEffortPublisherDoesNotFeedReliableSubscription) {
  auto context = make_context(false);
  Node node("mismatch", options_for(context));
  int count = 0;
  auto sub = node.create_subscription<String>("/m", QoS::default_qos(), [&](const String&) { ++count; });
  auto pub = node.create_publisher<String>("/m", QoS::sensor_data());
  pub->publish(String());
  SingleThreadedExecutor executor(context);
  executor.add_node(node);
  executor.spin_some();
  EXPECT_EQ(count, 0);
}

TEST(InProcessTest, TopicWithTwoTypesIsRejected) {
  auto context = make_context(false);
  Node node("types", options_for(context));
  auto pub = node.create_publisher<String>("/typed");
  EXPECT_THROW(node.create_publisher<sensor_msgs::msg::Image>("/typed"), std::invalid_argument);
}

TEST(InProcessTest, InvalidTopicNameIsRejected) {
  auto context = make_context(false);
  Node node("names", options_for(context));
  EXPECT_THROW(node.create_publisher<String>("/bad//name"), std::invalid_argument);
  EXPECT_THROW(node.create_publisher<String>("9lives"), std::invalid_argument);
}

TEST(InProcessTest, RelativeAndPrivateNamesResolveInTheNodeNamespace) {
  auto context = make_context(false);
  NodeOptions o = options_for(context);
  o.node_namespace = "/robot";
  o.remappings = {{"scan", "/base_scan"}};
  Node node("slam", o);
  EXPECT_EQ(node.resolve_topic("map"), "/robot/map");
  EXPECT_EQ(node.resolve_topic("~/debug"), "/robot/slam/debug");
  EXPECT_EQ(node.resolve_topic("/tf"), "/tf");
  EXPECT_EQ(node.resolve_topic("scan"), "/base_scan");
}

TEST(DdsTest, TwoParticipantsExchangeMessages) {
  auto a = make_context();
  auto b = make_context();
  Node talker("talker", options_for(a));
  Node listener("listener", options_for(b));
  const std::string topic = unique_topic("chatter");
  std::atomic<int> count{0};
  std::string last;
  std::mutex m;
  auto sub = listener.create_subscription<String>(topic, QoS::default_qos(), [&](const String& s) {
    std::lock_guard lock(m);
    last = s.data();
    ++count;
  });
  auto pub = talker.create_publisher<String>(topic);
  SingleThreadedExecutor executor(b);
  executor.add_node(listener);
  std::thread spinner([&] { executor.spin(); });
  ASSERT_TRUE(wait_for([&] { return pub->subscription_count() > 0; }));
  ASSERT_TRUE(wait_for([&] {
    String s;
    s.data("hello " + std::to_string(count.load()));
    pub->publish(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return count.load() >= 3;
  }));
  executor.cancel();
  spinner.join();
  std::lock_guard lock(m);
  EXPECT_EQ(last.rfind("hello ", 0), 0u);
}

TEST(DdsTest, LateJoinerReceivesTheLastLatchedMap) {
  auto a = make_context();
  Node mapper("mapper", options_for(a));
  const std::string topic = unique_topic("map");
  auto pub = mapper.create_publisher<nav_msgs::msg::OccupancyGrid>(topic, QoS::latched());
  for (std::uint32_t w : {3u, 4u, 5u}) {
    nav_msgs::msg::OccupancyGrid g;
    g.info().width(w);
    g.data(std::vector<std::int8_t>(w, 1));
    pub->publish(g);
  }
  // A process that starts later.
  auto b = make_context();
  Node viewer("viewer", options_for(b));
  std::atomic<std::uint32_t> width{0};
  std::atomic<int> count{0};
  auto sub = viewer.create_subscription<nav_msgs::msg::OccupancyGrid>(
      topic, QoS::latched(), [&](const nav_msgs::msg::OccupancyGrid& g) {
        width = g.info().width();
        ++count;
      });
  SingleThreadedExecutor executor(b);
  executor.add_node(viewer);
  EXPECT_TRUE(executor.spin_until([&] { return count.load() > 0; }, std::chrono::seconds(5)));
  EXPECT_EQ(width.load(), 5u);
  EXPECT_EQ(count.load(), 1);
}

TEST(DdsTest, LargeImagesCrossParticipants) {
  auto a = make_context();
  auto b = make_context();
  Node camera("camera", options_for(a));
  Node viewer("viewer", options_for(b));
  const std::string topic = unique_topic("image");
  std::atomic<int> count{0};
  std::atomic<bool> intact{true};
  auto sub = viewer.create_subscription<sensor_msgs::msg::Image>(
      topic, QoS::sensor_data(), [&](const sensor_msgs::msg::Image& img) {
        if (img.data().size() != 640u * 480 * 3 || img.data()[12345] != static_cast<std::uint8_t>(12345 % 251)) {
          intact = false;
        }
        ++count;
      });
  auto pub = camera.create_publisher<sensor_msgs::msg::Image>(topic, QoS::sensor_data());
  SingleThreadedExecutor executor(b);
  executor.add_node(viewer);
  std::thread spinner([&] { executor.spin(); });
  ASSERT_TRUE(wait_for([&] { return pub->subscription_count() > 0; }));
  sensor_msgs::msg::Image img;
  img.width(640);
  img.height(480);
  img.encoding("rgb8");
  img.step(640 * 3);
  img.data().resize(640u * 480 * 3);
  for (std::size_t i = 0; i < img.data().size(); ++i) img.data()[i] = static_cast<std::uint8_t>(i % 251);
  const bool got = wait_for([&] {
    pub->publish(img);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return count.load() >= 5;
  });
  executor.cancel();
  spinner.join();
  EXPECT_TRUE(got);
  EXPECT_TRUE(intact.load());
}

}  // namespace
}  // namespace vantage
