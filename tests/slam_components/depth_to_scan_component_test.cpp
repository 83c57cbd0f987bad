// vantage::mapping::DepthToScan on synthetic depth images with known geometry: a wall
// perpendicular to the optical axis at depth z is at range z / cos(angle) along every beam.

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <vantage/convert/image.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/executor.hpp>
#include <vantage/qos.hpp>

#include "sim_feed.hpp"
#include <sensor_msgs/msg/camera_info.hpp>
#include <sensor_msgs/msg/image.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>

namespace vantage::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The camera side: publishes camera info and depth images, receives the scans.
struct Camera {
  explicit Camera(const std::shared_ptr<Context>& context)
      : node("camera", testing::sim_node_options(context)) {
    info = node.create_publisher<sensor_msgs::msg::CameraInfo>("camera/rgb/camera_info",
                                                               QoS::sensor_data());
    depth = node.create_publisher<sensor_msgs::msg::Image>("camera/depth_registered/image_raw",
                                                           QoS::sensor_data());
    scan = node.create_subscription<sensor_msgs::msg::LaserScan>(
        "scan", QoS::sensor_data(),
        [this](const sensor_msgs::msg::LaserScan& m) { scans.push_back(m); });
  }
  void send_info() {
    info->publish(convert::camera_info(model, Time{}, "camera_rgb_optical_frame"));
  }
  void send_depth(const cv::Mat& image, const std::string& encoding, Time stamp) {
    auto msg = convert::to_message(image, encoding, stamp, "camera_rgb_optical_frame");
    ASSERT_TRUE(msg);
    depth->publish(*msg);
  }

  PinholeCamera model = PinholeCamera::from_fov(160, 120, 58.0 * kDeg, 45.0 * kDeg);
  Node node;
  std::shared_ptr<Publisher<sensor_msgs::msg::CameraInfo>> info;
  std::shared_ptr<Publisher<sensor_msgs::msg::Image>> depth;
  std::shared_ptr<Subscription<sensor_msgs::msg::LaserScan>> scan;
  std::vector<sensor_msgs::msg::LaserScan> scans;
};

struct Rig {
  explicit Rig(const testing::Parameters& parameters)
      : context(testing::make_context()),
        component(testing::make_component("vantage::mapping::DepthToScan", context, parameters)),
        camera(context),
        executor({.clock_publish_period = Duration(0)}, context) {
    if (component) executor.add_node(*component);
    executor.add_node(camera.node);
  }
  void run_for(double s) {
    t += s;
    executor.run_until(Time::from_seconds(t));
  }
  std::shared_ptr<Context> context;
  std::unique_ptr<Node> component;
  Camera camera;
  SimulationExecutor executor;
  double t = 0.0;
};

TEST(DepthToScanComponentTest, WallAndBoxAtKnownDepthsGiveTheirRanges) {
  Rig rig({{"scan_height", std::int64_t{5}}, {"output_frame", std::string("depth_scan")}});
  ASSERT_TRUE(rig.component);
  const PinholeCamera& cam = rig.camera.model;
  // A wall at 2 m; a box 1 m away in columns 60..69 of the middle rows; rows far from the centre
  // see a closer obstacle (0.6 m) that must not enter the scan.
  cv::Mat depth(cam.height, cam.width, CV_16UC1, cv::Scalar(2000));
  const int cy = static_cast<int>(cam.cy);
  depth(cv::Rect(60, cy - 10, 10, 20)).setTo(cv::Scalar(1000));
  depth(cv::Rect(0, 0, cam.width, cy - 10)).setTo(cv::Scalar(600));
  depth(cv::Rect(100, cy - 1, 4, 3)).setTo(cv::Scalar(0));  // invalid: no depth

  rig.camera.send_info();
  rig.run_for(0.01);
  const Time stamp = Time::from_seconds(0.5);
  rig.camera.send_depth(depth, "16UC1", stamp);
  rig.run_for(0.01);
  ASSERT_EQ(rig.camera.scans.size(), 1u);
  const sensor_msgs::msg::LaserScan& msg = rig.camera.scans[0];
  EXPECT_EQ(msg.header().frame_id(), "depth_scan");
  const PlanarScan scan = convert::from_message(msg);
  EXPECT_EQ(scan.stamp, stamp);
  ASSERT_EQ(scan.ranges.size(), static_cast<std::size_t>(cam.width));
  // The field of view is the image's: +-29 degrees, left edge at positive angles.
  EXPECT_NEAR(scan.angle_min, -std::atan((cam.width - 1 - cam.cx) / cam.fx), 1e-6);
  EXPECT_NEAR(scan.angle(scan.ranges.size() - 1), std::atan(cam.cx / cam.fx), 1e-6);

  // The box spans these angles (x = -optical x: column u is at -atan((u - cx) / fx)).
  const double box_hi = -std::atan((60.0 - cam.cx) / cam.fx);
  const double box_lo = -std::atan((69.0 - cam.cx) / cam.fx);
  const double tolerance = 2.0 * std::tan(30.0 * kDeg) * scan.angle_increment * 2.0 + 0.002;
  int finite = 0, on_box = 0;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r)) continue;
    ++finite;
    const double a = scan.angle(i);
    const bool box = a >= box_lo - 1e-9 && a <= box_hi + 1e-9;
    const bool near_box_edge = std::abs(a - box_lo) < 1.5 * scan.angle_increment ||
                               std::abs(a - box_hi) < 1.5 * scan.angle_increment;
    if (near_box_edge) continue;
    const double z = box ? 1.0 : 2.0;
    EXPECT_NEAR(r, z / std::cos(a), tolerance) << "beam " << i << " at " << a / kDeg << " deg";
    on_box += box;
  }
  EXPECT_GE(on_box, 6);
  EXPECT_GE(finite, static_cast<int>(0.9 * cam.width));
}

TEST(DepthToScanComponentTest, RangeLimitsAndFloatDepthsAreHonoured) {
  Rig rig({{"range_min", 0.5}, {"range_max", 3.0}});
  ASSERT_TRUE(rig.component);
  const PinholeCamera& cam = rig.camera.model;
  // Left half of the image at 4 m (beyond range_max), right half at 0.3 m (below range_min)
  // except a band at 1.5 m; NaN in a few columns.
  cv::Mat depth(cam.height, cam.width, CV_32FC1, cv::Scalar(4.0f));
  depth(cv::Rect(80, 0, 80, cam.height)).setTo(cv::Scalar(0.3f));
  depth(cv::Rect(120, 0, 20, cam.height)).setTo(cv::Scalar(1.5f));
  depth(cv::Rect(125, 0, 3, cam.height)).setTo(cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  rig.camera.send_info();
  rig.run_for(0.01);
  rig.camera.send_depth(depth, "32FC1", Time::from_seconds(1.0));
  rig.run_for(0.01);
  ASSERT_EQ(rig.camera.scans.size(), 1u);
  const PlanarScan scan = convert::from_message(rig.camera.scans[0]);
  EXPECT_EQ(rig.camera.scans[0].header().frame_id(), "camera_depth_frame");
  EXPECT_FLOAT_EQ(scan.range_min, 0.5f);
  EXPECT_FLOAT_EQ(scan.range_max, 3.0f);
  int in_band = 0;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r)) continue;
    // Only the 1.5 m band survives the limits.
    const double a = scan.angle(i);
    EXPECT_NEAR(r, 1.5 / std::cos(a), 0.02) << "beam " << i;
    ++in_band;
  }
  EXPECT_GE(in_band, 12);
  EXPECT_LE(in_band, 20);
}

TEST(DepthToScanComponentTest, WaitsForCameraInfoAndSkipsUnusableImages) {
  Rig rig({{"scan_height", std::int64_t{200}}});
  ASSERT_TRUE(rig.component);
  const PinholeCamera& cam = rig.camera.model;
  cv::Mat depth(cam.height, cam.width, CV_16UC1, cv::Scalar(2000));
  rig.camera.send_depth(depth, "16UC1", Time::from_seconds(0.1));
  rig.run_for(0.01);
  EXPECT_TRUE(rig.camera.scans.empty()) << "a scan before any camera info";
  rig.camera.send_info();
  rig.run_for(0.01);
  // 200 rows do not fit in a 120-row image: skipped, not a crash.
  rig.camera.send_depth(depth, "16UC1", Time::from_seconds(0.2));
  rig.run_for(0.01);
  EXPECT_TRUE(rig.camera.scans.empty());
  // A colour image on the depth topic is skipped too.
  cv::Mat colour(cam.height, cam.width, CV_8UC3, cv::Scalar(1, 2, 3));
  rig.camera.send_depth(colour, "rgb8", Time::from_seconds(0.3));
  rig.run_for(0.01);
  EXPECT_TRUE(rig.camera.scans.empty());
}

TEST(DepthToScanComponentTest, ParametersSetAtRunTimeApplyFromTheNextImage) {
  Rig rig({});
  ASSERT_TRUE(rig.component);
  ParameterStore& parameters = rig.component->parameters();
  const PinholeCamera& cam = rig.camera.model;
  const cv::Mat depth(cam.height, cam.width, CV_16UC1, cv::Scalar(2000));
  rig.camera.send_info();
  rig.run_for(0.01);
  rig.camera.send_depth(depth, "16UC1", Time::from_seconds(0.1));
  rig.run_for(0.01);

  EXPECT_TRUE(parameters.set("output_frame", std::string("depth_scan")).successful);
  EXPECT_TRUE(parameters.set("range_max", 1.5).successful);
  // Refused, and nothing of them applied: out of range, and inconsistent with range_max.
  EXPECT_FALSE(parameters.set("scan_height", std::int64_t{0}).successful);
  const SetParameterResult crossed = parameters.set("range_min", 2.0);
  EXPECT_FALSE(crossed.successful);
  EXPECT_NE(crossed.reason.find("range_min"), std::string::npos) << crossed.reason;
  rig.camera.send_depth(depth, "16UC1", Time::from_seconds(0.2));
  rig.run_for(0.01);

  ASSERT_EQ(rig.camera.scans.size(), 2u);
  EXPECT_EQ(rig.camera.scans[0].header().frame_id(), "camera_depth_frame");
  EXPECT_FLOAT_EQ(rig.camera.scans[0].range_max(), 10.0f);
  EXPECT_EQ(rig.camera.scans[1].header().frame_id(), "depth_scan");
  EXPECT_FLOAT_EQ(rig.camera.scans[1].range_max(), 1.5f);
  EXPECT_FLOAT_EQ(rig.camera.scans[1].range_min(), 0.45f);
  for (float r : rig.camera.scans[1].ranges()) EXPECT_FALSE(std::isfinite(r)) << "2 m > range_max";
}

TEST(DepthToScanComponentTest, BadParametersAreRejected) {
  auto context = testing::make_context();
  const std::vector<testing::Parameters> cases = {
      {{"range_min", 5.0}, {"range_max", 2.0}},
      {{"scan_height", std::int64_t{0}}},
      {{"output_frame", std::string()}},
  };
  for (const testing::Parameters& parameters : cases) {
    std::vector<std::string> errors;
    auto node =
        testing::make_component("vantage::mapping::DepthToScan", context, parameters, &errors);
    ASSERT_TRUE(node);
    EXPECT_FALSE(errors.empty()) << "accepted " << parameters.front().first;
  }
}

}  // namespace
}  // namespace vantage::mapping
