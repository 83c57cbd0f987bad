// `vantage topic echo|hz|list|info` in a second process: echo prints the demo talker's messages
// (the framework's "done when"), hz measures a publisher's rate, list -t shows pkg/msg/Type,
// info counts endpoints; bad input exits non-zero with a clear message.

#include <regex>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vantage/executor.hpp>
#include <vantage/node.hpp>

#include "child_process.hpp"
#include "test_support.hpp"
#include <sensor_msgs/msg/laser_scan.hpp>
#include <std_msgs/msg/string.hpp>

namespace vantage {
namespace {

using std_msgs::msg::String;
using testing::ChildProcess;
using testing::CommandResult;
using ::testing::HasSubstr;
using testing::run_vantage;
using testing::unique_topic;
using testing::wait_for;

NodeOptions options_for(const std::shared_ptr<Context>& context) {
  NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  return o;
}

/// A node in this test process with an executor spinning in the background.
class SpinningNode {
 public:
  explicit SpinningNode(const std::string& name)
      : context_(testing::make_context()), node_(name, options_for(context_)), executor_(context_) {
    executor_.add_node(node_);
    spinner_ = std::thread([this] { executor_.spin(); });
  }
  ~SpinningNode() {
    executor_.cancel();
    spinner_.join();
    executor_.remove_node(node_);
  }
  Node& node() { return node_; }

 private:
  std::shared_ptr<Context> context_;
  Node node_;
  SingleThreadedExecutor executor_;
  std::thread spinner_;
};

TEST(TopicEchoTest, EchoInASecondProcessPrintsTheDemoTalkersMessages) {
  // The demo composition exactly as a user runs it: talker and listener on /chatter.
  ChildProcess demo(
      {testing::vantage_cli(), "run", std::string(VANTAGE_SOURCE_DIR) + "/config/demo.yaml"});
  auto echo = run_vantage({"topic", "echo", "/chatter", "-n", "2"}, {}, std::chrono::seconds(20));
  EXPECT_TRUE(echo.finished) << echo << demo.output();
  EXPECT_EQ(echo.exit_code, 0) << echo;
  const std::regex message("data: 'Hello World: [0-9]+'\n---\n");
  const auto count = std::distance(std::sregex_iterator(echo.out.begin(), echo.out.end(), message),
                                   std::sregex_iterator());
  EXPECT_EQ(count, 2) << echo;
  // The listener of the same composition prints them too.
  EXPECT_TRUE(demo.wait_for_output("I heard: [Hello World: 1]")) << demo.output();
  EXPECT_THAT(demo.out(), HasSubstr("[talker]: Publishing: 'Hello World: 1'"));
}

TEST(TopicEchoTest, EchoOfATopicWithTheTypeGivenDecodesEveryField) {
  SpinningNode talker("scan_talker");
  const std::string topic = unique_topic("scan");
  auto pub = talker.node().create_publisher<sensor_msgs::msg::LaserScan>(topic, QoS::sensor_data());
  ChildProcess echo(
      {testing::vantage_cli(), "topic", "echo", topic, "sensor_msgs/msg/LaserScan", "--once"});
  sensor_msgs::msg::LaserScan scan;
  scan.header().frame_id("laser");
  scan.angle_min(-1.5f);
  scan.range_max(30.0f);
  scan.ranges({1.0f, 2.5f});
  ASSERT_TRUE(wait_for(
      [&] {
        pub->publish(scan);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        return !echo.running();
      },
      std::chrono::seconds(15)))
      << echo.output();
  EXPECT_EQ(echo.exit_code(), 0) << echo.output();
  const std::string out = echo.out();
  EXPECT_THAT(out, HasSubstr("frame_id: laser\n"));
  EXPECT_THAT(out, HasSubstr("angle_min: -1.5\n"));
  EXPECT_THAT(out, HasSubstr("range_max: 30.0\n"));
  EXPECT_THAT(out, HasSubstr("- 1.0\n"));
  EXPECT_THAT(out, HasSubstr("- 2.5\n"));
}

TEST(TopicEchoTest, EchoWithAnUnknownTypeNameExitsNonZeroWithAClearMessage) {
  // Repeated: the command fails fast, and must end every time (never hang on the way out).
  for (int i = 0; i < 8; ++i) {
    auto r = run_vantage({"topic", "echo", unique_topic("x"), "nope_msgs/msg/Nothing"}, {},
                         std::chrono::seconds(5));
    ASSERT_TRUE(r.finished) << "run " << i << " did not end within 5 s: " << r;
    EXPECT_EQ(r.exit_code, 1) << r;
    EXPECT_THAT(r.err, HasSubstr("unknown message type 'nope_msgs/msg/Nothing'"));
  }
}

TEST(TopicEchoTest, EchoOfATopicWithoutPublisherExitsNonZeroAfterTheTimeout) {
  const auto start = std::chrono::steady_clock::now();
  auto r = run_vantage({"topic", "echo", unique_topic("silent"), "--timeout", "0.5"});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(8));
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_THAT(r.err, HasSubstr("has no publisher"));
}

TEST(TopicHzTest, HzReportsThePublishersRate) {
  SpinningNode talker("hz_talker");
  const std::string topic = unique_topic("rate");
  auto pub = talker.node().create_publisher<String>(topic);
  auto timer = talker.node().create_wall_timer(std::chrono::milliseconds(50),
                                               [&] { pub->publish(String()); });
  auto r = run_vantage({"topic", "hz", topic, "--duration", "3"}, {}, std::chrono::seconds(20));
  ASSERT_EQ(r.exit_code, 0) << r;
  // The last report covers the whole window: 20 Hz within the scheduling noise of a busy host.
  const std::regex rate("average rate: ([0-9.]+)");
  std::vector<double> rates;
  for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), rate);
       it != std::sregex_iterator(); ++it) {
    rates.push_back(std::stod((*it)[1].str()));
  }
  ASSERT_FALSE(rates.empty()) << r;
  EXPECT_NEAR(rates.back(), 20.0, 3.0) << r;
  EXPECT_THAT(r.out, HasSubstr("window: "));
}

TEST(TopicHzTest, HzWithAnUnknownTypeNameExitsNonZero) {
  auto r = run_vantage({"topic", "hz", unique_topic("x"), "std_msgs/msg/Nope"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_THAT(r.err, HasSubstr("unknown message type 'std_msgs/msg/Nope'"));
}

TEST(TopicListTest, ListShowsTopicsAndWithTTheirTypesAsPkgMsgType) {
  SpinningNode node("list_talker");
  const std::string chat = unique_topic("chat");
  const std::string scan = unique_topic("scan");
  auto p1 = node.node().create_publisher<String>(chat);
  auto s2 = node.node().create_subscription<sensor_msgs::msg::LaserScan>(
      scan, QoS::sensor_data(), [](const sensor_msgs::msg::LaserScan&) {});
  auto typed = run_vantage({"topic", "list", "-t"});
  ASSERT_EQ(typed.exit_code, 0) << typed;
  EXPECT_THAT(typed.out, HasSubstr(chat + " [std_msgs/msg/String]\n"));
  EXPECT_THAT(typed.out, HasSubstr(scan + " [sensor_msgs/msg/LaserScan]\n"));
  auto plain = run_vantage({"topic", "list"});
  ASSERT_EQ(plain.exit_code, 0) << plain;
  EXPECT_THAT(plain.out, HasSubstr(chat + "\n"));
  EXPECT_THAT(plain.out, ::testing::Not(HasSubstr("[std_msgs/msg/String]")));
  // Service request/reply topics are not topics.
  EXPECT_THAT(typed.out, ::testing::Not(HasSubstr("Request")));
}

TEST(TopicInfoTest, InfoShowsTheTypeAndTheEndpointCounts) {
  SpinningNode a("info_a");
  SpinningNode b("info_b");
  const std::string topic = unique_topic("info");
  auto pub = a.node().create_publisher<String>(topic);
  auto sub1 = a.node().create_subscription<String>(topic, QoS::default_qos(), [](const String&) {});
  auto sub2 = b.node().create_subscription<String>(topic, QoS::default_qos(), [](const String&) {});
  auto r = run_vantage({"topic", "info", topic});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(r.out, "Type: std_msgs/msg/String\nPublisher count: 1\nSubscription count: 2\n") << r;
}

TEST(TopicInfoTest, InfoOfAnUnknownTopicExitsNonZero) {
  auto r = run_vantage({"topic", "info", unique_topic("nobody"), "--wait", "0.5"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_THAT(r.err, HasSubstr("unknown topic"));
}

TEST(TopicCliTest, EveryVerbHasHelp) {
  for (const char* verb : {"run", "container", "component", "topic", "param"}) {
    auto r = run_vantage({verb, "--help"});
    EXPECT_EQ(r.exit_code, 0) << r;
    EXPECT_THAT(r.out, HasSubstr("usage:")) << verb;
  }
  auto unknown = run_vantage({"frobnicate"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_THAT(unknown.err, HasSubstr("unknown verb 'frobnicate'"));
}

}  // namespace
}  // namespace vantage
