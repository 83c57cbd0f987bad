// PanoramaCapture in a simulated room: the service starts a turn on cmd_vel, the panorama comes
// out on /panorama with the room's depths, and its files are written; a capture without camera
// frames fails and says so.

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/executor.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/mapping/panorama_io.hpp>

#include "component_test_support.hpp"
#include "sim_robot.hpp"
#include <geometry_msgs/msg/twist.hpp>
#include <vantage_msgs/msg/panorama.hpp>
#include <vantage_msgs/msg/panorama_status.hpp>
#include <vantage_msgs/srv/capture_panorama.hpp>

namespace vantage::mapping {
namespace {

using vantage_msgs::msg::PanoramaStatus;
using vantage_msgs::srv::CapturePanorama;
namespace status = vantage_msgs::msg::PanoramaStatus_Constants;

// The room: 4 m x 3.6 m, inner wall faces at x = 0.05, 3.95 and y = 0.05, 3.55. The robot turns
// at its centre, so every wall lies within the simulated Xtion's 0.8 - 3.5 m depth range.
constexpr double kRoomX = 4.0, kRoomY = 3.6, kWall = 0.05;
const Pose2 kStart{2.0, 1.8, 0.3};

// Horizontal distance from (x, y) to the first inner wall face along azimuth a.
double wall_distance(double x, double y, double a) {
  const double c = std::cos(a), s = std::sin(a);
  double d = std::numeric_limits<double>::infinity();
  if (c > 1e-9) d = std::min(d, (kRoomX - kWall - x) / c);
  if (c < -1e-9) d = std::min(d, (kWall - x) / c);
  if (s > 1e-9) d = std::min(d, (kRoomY - kWall - y) / s);
  if (s < -1e-9) d = std::min(d, (kWall - y) / s);
  return d;
}

// A node that calls the service and records what the capture publishes.
struct Caller {
  explicit Caller(const std::shared_ptr<Context>& context)
      : node("caller", testing::sim_node_options(context)) {
    client = node.create_client<CapturePanorama>("/panorama_capture/capture");
    panoramas = node.create_subscription<vantage_msgs::msg::Panorama>(
        "/panorama", QoS{}.reliable().keep_last(4),
        [this](std::shared_ptr<const vantage_msgs::msg::Panorama> m) {
          received.push_back(std::move(m));
        });
    statuses = node.create_subscription<PanoramaStatus>(
        "/panorama/status", QoS::latched().keep_last(10),
        [this](const PanoramaStatus& s) { status_log.push_back(s); });
  }
  void request(std::uint64_t id, double speed) {
    CapturePanorama::Request r;
    r.capture_id(id);
    r.angular_speed(speed);
    ASSERT_TRUE(client->async_send_request(
        r, [this](std::shared_ptr<const CapturePanorama::Response> response) {
          replies.push_back(response);
        }));
  }
  bool finished() const {
    return !status_log.empty() && status_log.back().state() != status::CAPTURING;
  }

  Node node;
  std::shared_ptr<Client<CapturePanorama>> client;
  std::shared_ptr<Subscription<vantage_msgs::msg::Panorama>> panoramas;
  std::shared_ptr<Subscription<PanoramaStatus>> statuses;
  std::vector<std::shared_ptr<const vantage_msgs::msg::Panorama>> received;
  std::vector<std::shared_ptr<const CapturePanorama::Response>> replies;
  std::vector<PanoramaStatus> status_log;
};

TEST(PanoramaCaptureTest, ServiceTurnsTheBaseAndPublishesTheRoomAsAPanorama) {
  const auto out = testing::fresh_folder("capture");
  auto context = testing::make_context();
  testing::SimRobot robot(testing::sim_node_options(context),
                          testing::room_world(kRoomX, kRoomY, kStart));
  auto capture = testing::make_component(
      "vantage::mapping::PanoramaCapture", context,
      {{"output_directory", out.string()}, {"columns", std::int64_t{1440}}});
  ASSERT_TRUE(capture);
  Caller caller(context);
  SimulationExecutor executor({.clock_publish_period = Duration(0)}, context);
  robot.add_to(executor);
  for (Node* n : {capture.get(), &caller.node}) executor.add_node(*n);

  executor.run_until(Time::from_seconds(0.5));
  EXPECT_EQ(robot.frames_published(), 0u) << "the camera renders only during a capture";
  caller.request(7, 1.0);
  caller.request(8, 1.0);  // the second one finds it busy
  for (int step = 1; step <= 300 && !caller.finished(); ++step) {
    executor.run_until(Time::from_seconds(0.5 + 0.1 * step));
  }
  const double turned_at_end = robot.turned();
  executor.run_until(executor.now() + std::chrono::seconds(2));  // the base comes to rest

  ASSERT_EQ(caller.replies.size(), 2u);
  EXPECT_TRUE(caller.replies[0]->accepted()) << caller.replies[0]->message();
  EXPECT_FALSE(caller.replies[1]->accepted());
  EXPECT_NE(caller.replies[1]->message().find("busy"), std::string::npos);

  // The turn: cmd_vel at the requested speed, then a stop.
  ASSERT_GE(robot.commands().size(), 10u);
  EXPECT_DOUBLE_EQ(robot.commands().front().angular().z(), 1.0);
  EXPECT_DOUBLE_EQ(robot.commands().front().linear().x(), 0.0);
  EXPECT_DOUBLE_EQ(robot.commands().back().angular().z(), 0.0);
  const double fov = 58.0 * std::numbers::pi / 180.0;
  EXPECT_GE(turned_at_end, 2.0 * std::numbers::pi + fov);
  EXPECT_LT(turned_at_end, 2.0 * std::numbers::pi + fov + 0.5);
  EXPECT_NEAR(robot.turned(), turned_at_end, 0.3) << "the base stopped when the turn was done";
  const Pose2 rest = robot.ground_truth();
  EXPECT_NEAR(rest.x, kStart.x, 1e-6);
  EXPECT_NEAR(rest.y, kStart.y, 1e-6);

  // Status: CAPTURING, then DONE naming the files.
  ASSERT_GE(caller.status_log.size(), 2u);
  EXPECT_EQ(caller.status_log.front().state(), status::CAPTURING);
  EXPECT_EQ(caller.status_log.back().state(), status::DONE) << caller.status_log.back().message();
  EXPECT_EQ(caller.status_log.back().capture_id(), 7u);

  // The panorama: centred on the rotation axis at camera height, depths those of the room.
  ASSERT_EQ(caller.received.size(), 1u);
  const vantage_msgs::msg::Panorama& msg = *caller.received.front();
  EXPECT_EQ(msg.capture_id(), 7u);
  EXPECT_EQ(msg.header().frame_id(), "map");
  EXPECT_LT(convert::from_msg(msg.header().stamp()), convert::from_msg(msg.end_stamp()));
  auto panorama = convert::from_message(msg);
  ASSERT_TRUE(panorama) << panorama.error().message;
  EXPECT_NEAR(panorama->pose.translation().x(), kStart.x, 1e-6);
  EXPECT_NEAR(panorama->pose.translation().y(), kStart.y, 1e-6);
  EXPECT_NEAR(panorama->pose.translation().z(), 0.45, 1e-6);
  EXPECT_GE(panorama->frame_count, 60);  // about every 5 degrees over 360 + 58

  const CylindricalProjection& proj = panorama->projection;
  const Eigen::Vector3d centre = panorama->pose.translation();
  const double yaw0 = Pose2::from_isometry3(panorama->pose).yaw;
  std::vector<double> errors;
  int missing = 0;
  for (int c = 0; c < proj.columns; ++c) {
    for (int r = 0; r < proj.rows; r += 8) {
      // Rows inside the camera's 45 degree vertical field of view that see the walls (not the
      // floor or the ceiling at 2.5 m).
      const double h = proj.height(r);
      if (std::abs(std::atan(h)) > 0.35) continue;
      const double expected = wall_distance(centre.x(), centre.y(), yaw0 + proj.azimuth(c));
      const double z = centre.z() + h * expected;
      if (z < 0.05 || z > 2.45) continue;
      const std::uint16_t mm = panorama->depth.at<std::uint16_t>(r, c);
      if (mm == 0) {
        ++missing;
        continue;
      }
      errors.push_back(std::abs(mm * 1e-3 - expected));
    }
  }
  ASSERT_GT(errors.size(), 10000u);
  EXPECT_LT(static_cast<double>(missing) / static_cast<double>(errors.size()), 0.02);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.015) << "median depth error";
  EXPECT_LT(errors[errors.size() * 95 / 100], 0.04) << "95th percentile";

  // Files: the three of the panorama, which read back as what was published.
  const auto json = out / "panorama_0007.json";
  EXPECT_EQ(caller.status_log.back().files(), json.string());
  EXPECT_TRUE(std::filesystem::exists(out / "panorama_0007_rgb.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "panorama_0007_depth.png"));
  auto loaded = load_panorama(json);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->projection, panorama->projection);
  EXPECT_EQ(loaded->stamp, panorama->stamp);
  EXPECT_EQ(loaded->end_stamp, panorama->end_stamp);
  EXPECT_EQ(cv::countNonZero(loaded->depth != panorama->depth), 0);
}

TEST(PanoramaCaptureTest, WithoutCameraFramesTheCaptureFailsAndStopsTheBase) {
  auto context = testing::make_context();
  testing::SimRobot robot(testing::sim_node_options(context),
                          testing::room_world(kRoomX, kRoomY, kStart), {.publish_camera = false});
  auto capture = testing::make_component("vantage::mapping::PanoramaCapture", context,
                                         {{"frame_timeout_s", 2.0}});
  ASSERT_TRUE(capture);
  Caller caller(context);
  SimulationExecutor executor({.clock_publish_period = Duration(0)}, context);
  robot.add_to(executor);
  for (Node* n : {capture.get(), &caller.node}) executor.add_node(*n);
  executor.run_until(Time::from_seconds(0.2));
  caller.request(0, 0.0);
  executor.run_until(Time::from_seconds(1.9));
  ASSERT_EQ(caller.replies.size(), 1u);
  EXPECT_TRUE(caller.replies[0]->accepted());
  EXPECT_FALSE(caller.finished()) << "still waiting for frames";
  executor.run_until(Time::from_seconds(3.0));

  ASSERT_TRUE(caller.finished());
  const PanoramaStatus& last = caller.status_log.back();
  EXPECT_EQ(last.state(), status::FAILED);
  EXPECT_EQ(last.capture_id(), 1u) << "capture_id 0 takes the node's next number";
  EXPECT_NE(last.message().find("no camera frame"), std::string::npos) << last.message();
  EXPECT_TRUE(caller.received.empty());
  ASSERT_FALSE(robot.commands().empty());
  EXPECT_DOUBLE_EQ(robot.commands().front().angular().z(), 0.25) << "the default speed";
  EXPECT_DOUBLE_EQ(robot.commands().back().angular().z(), 0.0);

  // Idle again: a new request is accepted.
  caller.request(0, 0.0);
  executor.run_until(Time::from_seconds(3.1));
  ASSERT_EQ(caller.replies.size(), 2u);
  EXPECT_TRUE(caller.replies[1]->accepted());
  EXPECT_EQ(caller.status_log.back().capture_id(), 2u);
}

TEST(PanoramaCaptureTest, WithoutTransformsTheCaptureFailsNamingThem) {
  auto context = testing::make_context();
  testing::SimRobot robot(testing::sim_node_options(context),
                          testing::room_world(kRoomX, kRoomY, kStart),
                          {.publish_odometry_tf = false});
  auto capture = testing::make_component("vantage::mapping::PanoramaCapture", context,
                                         {{"frame_timeout_s", 2.0}, {"transform_timeout_s", 0.5}});
  ASSERT_TRUE(capture);
  Caller caller(context);
  SimulationExecutor executor({.clock_publish_period = Duration(0)}, context);
  robot.add_to(executor);
  for (Node* n : {capture.get(), &caller.node}) executor.add_node(*n);
  caller.request(4, 0.0);
  executor.run_until(Time::from_seconds(3.0));

  ASSERT_TRUE(caller.finished());
  const PanoramaStatus& last = caller.status_log.back();
  EXPECT_EQ(last.state(), status::FAILED);
  EXPECT_EQ(last.capture_id(), 4u);
  EXPECT_GT(robot.frames_published(), 10u) << "the camera was there";
  EXPECT_NE(last.message().find("without a transform"), std::string::npos) << last.message();
  EXPECT_NE(last.message().find("camera_rgb_optical_frame"), std::string::npos) << last.message();
  EXPECT_EQ(last.frame_count(), 0u);
  EXPECT_TRUE(caller.received.empty());
  EXPECT_DOUBLE_EQ(robot.commands().back().angular().z(), 0.0) << "the base is stopped";
}

// The capture and a caller, without a robot: for what the service answers.
struct CaptureAlone {
  CaptureAlone()
      : context(testing::make_context()),
        capture(testing::make_component("vantage::mapping::PanoramaCapture", context, {})),
        caller(context),
        executor({.clock_publish_period = Duration(0)}, context) {
    if (capture) executor.add_node(*capture);
    executor.add_node(caller.node);
  }
  std::shared_ptr<Context> context;
  std::unique_ptr<Node> capture;
  Caller caller;
  SimulationExecutor executor;
};

TEST(PanoramaCaptureTest, RefusesASpeedOutOfRange) {
  CaptureAlone rig;
  ASSERT_TRUE(rig.capture);
  rig.executor.run_until(Time::from_seconds(0.05));
  rig.caller.request(3, 5.0);
  rig.executor.run_until(Time::from_seconds(0.1));
  ASSERT_EQ(rig.caller.replies.size(), 1u);
  EXPECT_FALSE(rig.caller.replies[0]->accepted());
  EXPECT_NE(rig.caller.replies[0]->message().find("angular_speed"), std::string::npos);
  EXPECT_TRUE(rig.caller.status_log.empty());
}

TEST(PanoramaCaptureTest, ParametersSetAtRunTimeApplyFromTheNextCapture) {
  CaptureAlone rig;
  ASSERT_TRUE(rig.capture);
  ParameterStore& parameters = rig.capture->parameters();
  EXPECT_TRUE(parameters.set("angular_speed", 0.5).successful);
  EXPECT_FALSE(parameters.set("angular_speed", 5.0).successful) << "out of range";
  EXPECT_FALSE(parameters.set("control_period_s", 0.1).successful) << "the timer's period";
  EXPECT_FALSE(parameters.set("max_depth", 0.2).successful) << "below min_depth";
  rig.caller.request(1, 0.0);
  rig.executor.run_until(Time::from_seconds(0.05));
  ASSERT_EQ(rig.caller.replies.size(), 1u);
  EXPECT_TRUE(rig.caller.replies[0]->accepted());
  EXPECT_NE(rig.caller.replies[0]->message().find("0.50 rad/s"), std::string::npos)
      << rig.caller.replies[0]->message();
}

}  // namespace
}  // namespace vantage::mapping
