#include "sim_robot.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include <vantage/base/pose2.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/qos.hpp>

namespace vantage::mapping::testing {

sim::SimulationOptions quiet_simulation(std::uint64_t seed) {
  sim::SimulationOptions o;
  o.seed = seed;
  o.odometry.linear_noise = 0.0;
  o.odometry.angular_noise = 0.0;
  o.odometry.angular_per_linear_noise = 0.0;
  return o;
}

sim::World room_world(double size_x, double size_y, const Pose2& start) {
  grid::GridGeometry g;
  g.origin = {0.0, 0.0};
  g.resolution = 0.05;
  g.width = static_cast<int>(std::lround(size_x / g.resolution));
  g.height = static_cast<int>(std::lround(size_y / g.resolution));
  grid::OccupancyGrid map(g, grid::kFree);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (x == 0 || y == 0 || x == g.width - 1 || y == g.height - 1) {
        map.at({x, y}) = grid::kOccupied;
      }
    }
  }
  sim::WorldProperties p;
  p.name = "room";
  auto world = sim::World::create(std::move(map), p, {}, start);
  EXPECT_TRUE(world) << (world ? "" : world.error().message);
  return std::move(*world);
}

SimRobot::SimRobot(const NodeOptions& options, sim::World world, SimRobotOptions robot)
    : Node("sim_robot", options), options_(robot), tf_(*this), tf_static_(*this) {
  auto sim = sim::Simulation::create(std::move(world), options_.simulation);
  EXPECT_TRUE(sim) << (sim ? "" : sim.error().message);
  sim_ = std::move(*sim);

  const sim::LaserOptions& laser = sim_->options().laser;
  const sim::CameraOptions& camera = sim_->options().camera;
  const Time zero;
  tf_static_.send("map", "odom", zero, Eigen::Isometry3d::Identity());
  const Pose2 laser_mount = laser.mount.planar();
  Eigen::Isometry3d base_laser = laser_mount.to_isometry3();
  base_laser.translation().z() = laser.mount.z;
  tf_static_.send("base_link", laser.frame_id, zero, base_laser);
  tf_static_.send("base_link", camera.frame_id, zero, sim_->camera().optical_pose(Pose2{}));

  scan_publisher_ = create_publisher<sensor_msgs::msg::LaserScan>("scan", QoS::sensor_data());
  rgb_publisher_ =
      create_publisher<sensor_msgs::msg::Image>("camera/rgb/image_raw", QoS::sensor_data());
  depth_publisher_ = create_publisher<sensor_msgs::msg::Image>("camera/depth_registered/image_raw",
                                                               QoS::sensor_data());
  info_publisher_ =
      create_publisher<sensor_msgs::msg::CameraInfo>("camera/rgb/camera_info", QoS::sensor_data());
  cmd_subscription_ = create_subscription<geometry_msgs::msg::Twist>(
      "cmd_vel", QoS::default_qos(), [this](const geometry_msgs::msg::Twist& t) {
        commands_.push_back(t);
        sim_->command({t.linear().x(), t.angular().z()});
      });
  timer_ = create_timer(options_.step, [this] { step(); });
}

void SimRobot::step() {
  sim::SensorDemand demand;
  demand.laser = options_.publish_scan;
  demand.camera = options_.publish_camera && (rgb_publisher_->subscription_count() > 0 ||
                                              depth_publisher_->subscription_count() > 0);
  sim::StepOutput out = sim_->advance_to(now(), demand);
  for (const sim::OdometrySample& o : out.odometry) {
    if (last_yaw_) turned_ += std::abs(angle_diff(o.ground_truth.yaw, *last_yaw_));
    last_yaw_ = o.ground_truth.yaw;
    if (options_.publish_odometry_tf) {
      tf_.send("odom", "base_link", o.stamp, o.ground_truth.to_isometry3());
    }
  }
  const sim::LaserOptions& laser = sim_->options().laser;
  for (const sim::ScanSample& s : out.scans) {
    scan_publisher_->publish(convert::to_message(s.scan, laser.frame_id, laser.scan_time));
  }
  const std::string& camera_frame = sim_->options().camera.frame_id;
  for (const sim::CameraFrame& f : out.frames) {
    auto rgb = convert::to_message(f.image.rgb, "rgb8", f.stamp, camera_frame);
    auto depth = convert::to_message(f.image.depth, "16UC1", f.stamp, camera_frame);
    ASSERT_TRUE(rgb && depth);
    info_publisher_->publish(
        convert::camera_info(sim_->camera().intrinsics(), f.stamp, camera_frame));
    rgb_publisher_->publish(std::move(*rgb));
    depth_publisher_->publish(std::move(*depth));
    ++frames_published_;
  }
}

}  // namespace vantage::mapping::testing
