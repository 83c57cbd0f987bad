#pragma once
// The simulated robot for the mapping component tests: a node that steps vantage::sim on the
// node clock and publishes what a robot driver would (scan, camera images and info, TF), taking
// cmd_vel. Localisation is perfect: map -> odom is the identity and odom -> base_link the
// simulator's ground truth, so that the maps can be checked against the world.

#include <memory>
#include <optional>
#include <vector>

#include <vantage/node.hpp>
#include <vantage/sim/simulation.hpp>
#include <vantage/tf/transform_broadcaster.hpp>

#include <geometry_msgs/msg/twist.hpp>
#include <sensor_msgs/msg/camera_info.hpp>
#include <sensor_msgs/msg/image.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>

namespace vantage::mapping::testing {

struct SimRobotOptions {
  sim::SimulationOptions simulation;
  Duration step = std::chrono::milliseconds(10);  ///< simulated time between advance_to calls
  bool publish_scan = true;
  bool publish_camera = true;       ///< rendered only while a subscriber listens
  bool publish_odometry_tf = true;  ///< odom -> base_link (false: the robot is not localised)
};

/// Simulator options without noise on odometry (ground truth is published anyway).
sim::SimulationOptions quiet_simulation(std::uint64_t seed = 1);

/// A rectangular room of size_x x size_y metres, walls one 5 cm cell thick on its border (inner
/// faces at 0.05 and size - 0.05), robot starting at `start`.
sim::World room_world(double size_x, double size_y, const Pose2& start);

class SimRobot : public Node {
 public:
  SimRobot(const NodeOptions& options, sim::World world, SimRobotOptions robot = {});

  const sim::Simulation& simulation() const { return *sim_; }
  /// Every cmd_vel received, in order.
  const std::vector<geometry_msgs::msg::Twist>& commands() const { return commands_; }
  /// Sum of |yaw change| of the ground truth over the samples published so far (radians).
  double turned() const { return turned_; }
  std::size_t frames_published() const { return frames_published_; }

 private:
  void step();

  SimRobotOptions options_;
  std::optional<sim::Simulation> sim_;
  tf::TransformBroadcaster tf_;
  tf::StaticTransformBroadcaster tf_static_;
  std::shared_ptr<Publisher<sensor_msgs::msg::LaserScan>> scan_publisher_;
  std::shared_ptr<Publisher<sensor_msgs::msg::Image>> rgb_publisher_;
  std::shared_ptr<Publisher<sensor_msgs::msg::Image>> depth_publisher_;
  std::shared_ptr<Publisher<sensor_msgs::msg::CameraInfo>> info_publisher_;
  std::shared_ptr<Subscription<geometry_msgs::msg::Twist>> cmd_subscription_;
  std::shared_ptr<Timer> timer_;
  std::vector<geometry_msgs::msg::Twist> commands_;
  std::optional<double> last_yaw_;
  double turned_ = 0.0;
  std::size_t frames_published_ = 0;
};

}  // namespace vantage::mapping::testing
