#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <vantage/context.hpp>
#include <vantage/executor.hpp>
#include <vantage/node.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/tf/transform_broadcaster.hpp>
#include <vantage/tf/transform_listener.hpp>

#include "tf_test_support.hpp"

namespace vantage::tf {
namespace {

using ::testing::HasSubstr;
using testing::isometry_near;
using testing::make_iso;
using ::testing::Not;
using tf2_msgs::msg::TFMessage;

constexpr double kPi = std::numbers::pi;

Time sec(double s) {
  return Time::from_seconds(s);
}

std::shared_ptr<Context> in_process_context() {
  ContextOptions options;
  options.enable_dds = false;
  return Context::create(options);
}

std::shared_ptr<Context> dds_context() {
  ContextOptions options;
  options.localhost_only = true;
  return Context::create(options);
}

NodeOptions options_for(const std::shared_ptr<Context>& context) {
  NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  return o;
}

void spin(const std::shared_ptr<Context>& context, std::initializer_list<Node*> nodes) {
  SingleThreadedExecutor executor(context);
  for (Node* n : nodes) executor.add_node(*n);
  executor.spin_some();
  for (Node* n : nodes) executor.remove_node(*n);
}

TEST(TransformListenerTest, BroadcastTransformsReachTheBufferThroughTheListener) {
  auto context = in_process_context();
  Node robot("robot", options_for(context));
  Node planner("planner", options_for(context));
  TransformBuffer buffer;
  TransformListener listener(planner, buffer);
  TransformBroadcaster broadcaster(robot);
  StaticTransformBroadcaster statics(robot);
  statics.send("base_link", "laser", sec(0), make_iso(0.5, 0, 0.2, 0, 0, kPi));
  broadcaster.send({convert::make_transform_stamped("map", "odom", sec(1), make_iso(1, 0, 0, 0, 0, kPi / 2)),
                    convert::make_transform_stamped("odom", "base_link", sec(1), make_iso(2, 0, 0))});
  broadcaster.send("odom", "base_link", sec(2), make_iso(4, 0, 0));
  spin(context, {&planner});
  EXPECT_EQ(listener.accepted_count(), 4u);
  EXPECT_EQ(listener.rejected_count(), 0u);
  auto map_T_laser = buffer.lookup("map", "laser", sec(1));
  ASSERT_TRUE(map_T_laser) << map_T_laser.error().message;
  EXPECT_TRUE(isometry_near(*map_T_laser, make_iso(1, 2.5, 0.2, 0, 0, -kPi / 2)));
  auto odom_T_base = buffer.lookup("odom", "base_link", sec(1.5));
  ASSERT_TRUE(odom_T_base);
  EXPECT_NEAR(odom_T_base->translation().x(), 3.0, 1e-12);
  EXPECT_THAT(buffer.all_frames_as_yaml(), HasSubstr("broadcaster: 'received on /tf_static'"));
}

TEST(TransformListenerTest, LateStaticSubscriberGetsEveryStaticInOneMessage) {
  auto context = in_process_context();
  Node robot("robot", options_for(context));
  StaticTransformBroadcaster statics(robot);
  statics.send("base_link", "laser", sec(0), make_iso(0.5, 0, 0.2));
  statics.send("base_link", "camera_link", sec(0), make_iso(0.1, 0, 1.0));
  statics.send("camera_link", "camera_rgb_optical_frame", sec(0),
               make_iso(0, 0, 0, -kPi / 2, 0, -kPi / 2));
  EXPECT_EQ(statics.transforms().size(), 3u);

  Node late("late", options_for(context));
  std::vector<std::size_t> message_sizes;
  auto raw = late.create_subscription<TFMessage>(
      "/tf_static", TransformListener::static_qos(),
      [&](const TFMessage& m) { message_sizes.push_back(m.transforms().size()); });
  TransformBuffer buffer;
  TransformListener listener(late, buffer);
  spin(context, {&late});
  EXPECT_EQ(message_sizes, (std::vector<std::size_t>{3u}));
  EXPECT_EQ(listener.accepted_count(), 3u);
  auto laser_T_optical = buffer.lookup("laser", "camera_rgb_optical_frame", Time());
  ASSERT_TRUE(laser_T_optical) << laser_T_optical.error().message;
  EXPECT_TRUE(testing::vector_near(*laser_T_optical * Eigen::Vector3d(0, 0, 2), {1.6, 0, 0.8}));
}

TEST(TransformListenerTest, LateSubscriberGetsTheStaticsOfEveryBroadcaster) {
  auto context = in_process_context();
  Node base("base", options_for(context));
  Node camera("camera", options_for(context));
  StaticTransformBroadcaster base_statics(base);
  StaticTransformBroadcaster camera_statics(camera);
  base_statics.send("base_link", "laser", sec(0), make_iso(0.5, 0, 0.2));
  camera_statics.send("base_link", "camera_link", sec(0), make_iso(0.1, 0, 1.0));
  Node late("late", options_for(context));
  TransformBuffer buffer;
  TransformListener listener(late, buffer);
  spin(context, {&late});
  EXPECT_TRUE(buffer.can_transform("laser", "camera_link", Time()));
}

TEST(TransformListenerTest, StaticBroadcasterReplacesATransformWithTheSameChild) {
  auto context = in_process_context();
  Node robot("robot", options_for(context));
  StaticTransformBroadcaster statics(robot);
  statics.send("base_link", "laser", sec(0), make_iso(0.5, 0, 0.2));
  statics.send("base_link", "laser", sec(0), make_iso(0.7, 0, 0.2));
  ASSERT_EQ(statics.transforms().size(), 1u);
  EXPECT_DOUBLE_EQ(statics.transforms()[0].transform().translation().x(), 0.7);
  Node late("late", options_for(context));
  TransformBuffer buffer;
  TransformListener listener(late, buffer);
  spin(context, {&late});
  EXPECT_NEAR(buffer.lookup("base_link", "laser", Time())->translation().x(), 0.7, 1e-12);
}

TEST(TransformListenerTest, QosMatchesTf2Ros) {
  EXPECT_EQ(TransformListener::dynamic_qos(), QoS{}.keep_last(100));
  EXPECT_EQ(TransformListener::static_qos(), QoS{}.transient_local().keep_last(100));
  EXPECT_EQ(TransformBroadcaster::qos(), QoS{}.keep_last(100));
  EXPECT_EQ(StaticTransformBroadcaster::qos(), QoS{}.transient_local().keep_last(1));
  EXPECT_TRUE(qos_compatible(StaticTransformBroadcaster::qos(), TransformListener::static_qos()));
  EXPECT_TRUE(qos_compatible(TransformBroadcaster::qos(), TransformListener::dynamic_qos()));
}

class MalformedTransformTest : public ::testing::Test {
 protected:
  MalformedTransformTest()
      : context_(in_process_context()),
        sender_("sender", options_for(context_)),
        receiver_("receiver", options_for(context_)),
        listener_(receiver_, buffer_),
        broadcaster_(sender_),
        log_sink_(std::make_shared<spdlog::sinks::ostream_sink_mt>(log_)) {
    receiver_.logger().sinks().push_back(log_sink_);
  }
  ~MalformedTransformTest() override {
    auto& sinks = receiver_.logger().sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), log_sink_), sinks.end());
  }

  void deliver() { spin(context_, {&receiver_}); }

  std::shared_ptr<Context> context_;
  Node sender_;
  Node receiver_;
  TransformBuffer buffer_;
  TransformListener listener_;
  TransformBroadcaster broadcaster_;
  std::ostringstream log_;
  std::shared_ptr<spdlog::sinks::ostream_sink_mt> log_sink_;
};

TEST_F(MalformedTransformTest, NanIsRejectedWithAWarningNamingTheFrames) {
  auto t = convert::make_transform_stamped("odom", "base_link", sec(1), make_iso(1, 0, 0));
  t.transform().rotation().z(std::nan(""));
  broadcaster_.send(t);
  deliver();
  EXPECT_EQ(listener_.rejected_count(), 1u);
  EXPECT_EQ(listener_.accepted_count(), 0u);
  EXPECT_FALSE(buffer_.has_frame("base_link"));
  EXPECT_THAT(log_.str(), HasSubstr("odom -> base_link"));
  EXPECT_THAT(log_.str(), HasSubstr("non-finite"));
}

TEST_F(MalformedTransformTest, NonUnitQuaternionIsNormalised) {
  auto t = convert::make_transform_stamped("odom", "base_link", sec(1), make_iso(0, 0, 0));
  // 90 degrees about z, scaled by 2.
  t.transform().rotation().x(0.0);
  t.transform().rotation().y(0.0);
  t.transform().rotation().z(std::sqrt(2.0));
  t.transform().rotation().w(std::sqrt(2.0));
  auto slightly_off = convert::make_transform_stamped("base_link", "laser", sec(1), make_iso(0, 0, 0));
  slightly_off.transform().rotation().w(1.0 + 1e-5);
  broadcaster_.send({t, slightly_off});
  deliver();
  EXPECT_EQ(listener_.accepted_count(), 2u);
  EXPECT_EQ(listener_.normalized_count(), 1u);
  auto r = buffer_.lookup("odom", "base_link", sec(1));
  ASSERT_TRUE(r);
  EXPECT_TRUE(isometry_near(*r, make_iso(0, 0, 0, 0, 0, kPi / 2), 1e-12));
  EXPECT_THAT(log_.str(), HasSubstr("quaternion norm 2.000000, normalised"));
  EXPECT_THAT(log_.str(), Not(HasSubstr("base_link -> laser")));
}

TEST_F(MalformedTransformTest, ZeroQuaternionIsRejected) {
  auto t = convert::make_transform_stamped("odom", "base_link", sec(1), make_iso(0, 0, 0));
  t.transform().rotation().w(0.0);
  broadcaster_.send(t);
  deliver();
  EXPECT_EQ(listener_.rejected_count(), 1u);
  EXPECT_THAT(log_.str(), HasSubstr("zero quaternion"));
}

TEST_F(MalformedTransformTest, TransformsTheBufferRefusesAreCountedAndLogged) {
  broadcaster_.send("base_link", "laser", sec(1), make_iso(0, 0, 0));
  broadcaster_.send("odom", "laser", sec(1), make_iso(0, 0, 0));
  broadcaster_.send("", "laser", sec(1), make_iso(0, 0, 0));
  deliver();
  EXPECT_EQ(listener_.accepted_count(), 1u);
  EXPECT_EQ(listener_.rejected_count(), 2u);
  EXPECT_THAT(log_.str(), HasSubstr("second parent 'odom'"));
  EXPECT_THAT(log_.str(), HasSubstr("parent frame name is empty"));
}

TEST_F(MalformedTransformTest, RepeatedWarningsAreThrottled) {
  auto t = convert::make_transform_stamped("odom", "base_link", sec(1), make_iso(1, 0, 0));
  t.transform().translation().x(std::nan(""));
  for (int i = 0; i < 12; ++i) {
    broadcaster_.send(t);
    deliver();
  }
  EXPECT_EQ(listener_.rejected_count(), 12u);
  const std::string log = log_.str();
  std::size_t lines = 0;
  for (std::size_t p = log.find("non-finite"); p != std::string::npos;
       p = log.find("non-finite", p + 1)) {
    ++lines;
  }
  EXPECT_EQ(lines, 2u);
  EXPECT_THAT(log, HasSubstr("(10 times so far)"));
}

TEST(TransformListenerTest, StaticOnlyListenerIgnoresTf) {
  auto context = in_process_context();
  Node robot("robot", options_for(context));
  Node sensor("sensor", options_for(context));
  TransformBuffer buffer;
  TransformListenerOptions options;
  options.static_only = true;
  auto listener = TransformListener::create(sensor, buffer, options);
  ASSERT_TRUE(listener);
  TransformBroadcaster broadcaster(robot);
  StaticTransformBroadcaster statics(robot);
  broadcaster.send("odom", "base_link", sec(1), make_iso(1, 0, 0));
  statics.send("base_link", "laser", sec(0), make_iso(0.5, 0, 0.2));
  spin(context, {&sensor});
  EXPECT_TRUE(buffer.can_transform("base_link", "laser", Time()));
  EXPECT_FALSE(buffer.has_frame("odom"));
}

TEST(TransformListenerTest, OptionsAreValidated) {
  auto context = in_process_context();
  Node node("n", options_for(context));
  TransformBuffer buffer;
  TransformListenerOptions no_static_topic;
  no_static_topic.tf_static_topic = "";
  auto empty = TransformListener::create(node, buffer, no_static_topic);
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().code, TfError::kInvalidOptions);
  EXPECT_THAT(empty.error().message, HasSubstr("tf_static_topic"));
  TransformListenerOptions negative;
  negative.quaternion_tolerance = -1.0;
  EXPECT_FALSE(TransformListener::create(node, buffer, negative));
  TransformListenerOptions static_only;
  static_only.tf_topic = "";
  static_only.static_only = true;
  EXPECT_TRUE(TransformListener::create(node, buffer, static_only));
}

TEST(TransformListenerTest, ListenerInAnotherParticipantGetsStaticsAndDynamicsOverDds) {
  auto robot_context = dds_context();
  auto station_context = dds_context();
  auto robot = std::make_unique<Node>("robot", options_for(robot_context));
  auto statics = std::make_unique<StaticTransformBroadcaster>(*robot);
  auto broadcaster = std::make_unique<TransformBroadcaster>(*robot);
  statics->send("base_link", "laser", sec(0), make_iso(0.5, 0, 0.2, 0, 0, kPi));
  statics->send("base_link", "camera_link", sec(0), make_iso(0.1, 0, 1.0));

  Node station("station", options_for(station_context));
  TransformBuffer buffer;
  auto listener = std::make_unique<TransformListener>(station, buffer);
  SingleThreadedExecutor executor(station_context);
  executor.add_node(station);
  const bool statics_arrived =
      executor.spin_until([&] { return buffer.can_transform("laser", "camera_link", Time()); },
                          std::chrono::seconds(10));
  // /tf is volatile: keep sending until the listener is matched and has a sample.
  std::int64_t k = 0;
  const bool dynamics_arrived = executor.spin_until(
      [&] {
        ++k;
        broadcaster->send("odom", "base_link", Time(k * 1'000'000), make_iso(k, 0, 0));
        return buffer.can_transform("odom", "laser", Time());
      },
      std::chrono::seconds(10));
  executor.remove_node(station);
  // Writers go first, so that no sample is in flight while the readers are deleted.
  broadcaster.reset();
  statics.reset();
  robot.reset();
  EXPECT_TRUE(statics_arrived) << buffer.all_frames_as_string();
  ASSERT_TRUE(dynamics_arrived) << buffer.all_frames_as_string();
  auto r = buffer.lookup_stamped("odom", "laser", Time());
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->transform.translation().x(), r->stamp.seconds() * 1000.0 + 0.5, 1e-9);
  listener.reset();
}

}  // namespace
}  // namespace vantage::tf
