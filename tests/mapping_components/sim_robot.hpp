#pragma once
// The simulated robot of the mapping and SLAM component tests: the SimWorld component
// (vantage::hw, loaded from its plugin as a container loads it) in a world written to a
// temporary world folder, plus a probe node beside it that records what a test checks (the
// cmd_vel commands, the ground truth and the odometry, the camera frames) and stands in for
// what the test does not run:
//   - localisation, when `localised`: map -> odom is the identity on /tf_static. With odometry
//     drift 0 and the odom frame starting at the world pose, odom is then the world frame, so
//     that the maps can be checked against the world;
//   - a driver, when `drive` is set: cmd_vel every `drive_period` from drive(node time in s).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vantage/base/pose2.hpp>
#include <vantage/executor.hpp>
#include <vantage/node.hpp>
#include <vantage/sim/drive.hpp>
#include <vantage/sim/world.hpp>
#include <vantage/tf/transform_broadcaster.hpp>

#include <geometry_msgs/msg/twist.hpp>
#include <nav_msgs/msg/odometry.hpp>
#include <sensor_msgs/msg/camera_info.hpp>
#include <sensor_msgs/msg/image.hpp>

namespace vantage::mapping::testing {

struct SimRobotOptions {
  std::uint64_t seed = 1;  ///< SimWorld's seed
  /// SimWorld's odometry noise (odometry.*_noise) is its default times this; 0 = none.
  double odometry_drift = 0.0;
  /// odometry.start_at_world_pose: odom starts at the start pose in the world frame.
  bool start_at_world_pose = true;
  bool localised = true;            ///< map -> odom is the identity (see above)
  bool publish_camera = true;       ///< false: the camera topics go nowhere (a robot without one)
  bool publish_odometry_tf = true;  ///< SimWorld's publish_tf (false: the robot is not localised)
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  /// Velocity command as a function of node time in seconds; empty: no driver.
  std::function<sim::VelocityCommand(double)> drive = {};
  Duration drive_period = std::chrono::milliseconds(10);
};

/// A rectangular room of size_x x size_y metres, walls one 5 cm cell thick on its border (inner
/// faces at 0.05 and size - 0.05), robot starting at `start`.
sim::World room_world(double size_x, double size_y, const Pose2& start);

class SimRobot {
 public:
  /// `options`: the context and the parameters every node of the test shares (use_sim_time).
  SimRobot(const NodeOptions& options, sim::World world, SimRobotOptions robot = {});
  ~SimRobot();
  SimRobot(const SimRobot&) = delete;
  SimRobot& operator=(const SimRobot&) = delete;

  /// SimWorld and the probe, on `executor` / off it (no more messages from the robot).
  void add_to(Executor& executor);
  void remove_from(Executor& executor);
  /// The SimWorld node (nullptr when it was refused; the test has failed then).
  Node* sim_world() const { return sim_world_.get(); }

  /// The world as the test made it (SimWorld loaded it from a folder written from it).
  const sim::World& world() const { return world_; }
  /// world <- base_link at the first ground-truth sample (the start pose).
  Pose2 start_pose() const { return start_.value_or(world_.start_pose().value_or(Pose2{})); }
  /// world <- base_link at the latest ground-truth sample (ground_truth/odom, 50 Hz).
  Pose2 ground_truth() const { return truth_; }
  /// odom <- base_link at the latest odometry sample (odom, with drift).
  Pose2 odometry() const { return odometry_; }
  /// Every cmd_vel SimWorld received, in order.
  const std::vector<geometry_msgs::msg::Twist>& commands() const { return commands_; }
  /// Sum of |yaw change| of the ground truth over its samples so far (radians).
  double turned() const { return turned_; }
  /// Camera frames SimWorld published. It renders only while someone listens to the camera;
  /// the probe counts the frames only while another node does (it would make SimWorld render
  /// otherwise), and may miss the first frame after that node subscribed.
  std::size_t frames_published() const { return frames_published_; }

 private:
  void on_ground_truth(const nav_msgs::msg::Odometry& m);
  void watch_camera();

  sim::World world_;
  std::filesystem::path folder_;
  std::unique_ptr<Node> sim_world_;
  Node probe_;
  tf::StaticTransformBroadcaster tf_static_;
  std::shared_ptr<Subscription<geometry_msgs::msg::Twist>> cmd_subscription_;
  std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> truth_subscription_;
  std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> odom_subscription_;
  std::shared_ptr<Publisher<sensor_msgs::msg::CameraInfo>> camera_watch_;
  std::shared_ptr<Subscription<sensor_msgs::msg::Image>> frame_counter_;
  std::shared_ptr<Publisher<geometry_msgs::msg::Twist>> cmd_publisher_;
  std::shared_ptr<Timer> drive_timer_;
  std::shared_ptr<Timer> watch_timer_;
  std::vector<geometry_msgs::msg::Twist> commands_;
  std::optional<Pose2> start_;
  Pose2 truth_;
  Pose2 odometry_;
  double turned_ = 0.0;
  std::size_t frames_published_ = 0;
};

}  // namespace vantage::mapping::testing
