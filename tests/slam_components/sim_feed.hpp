#pragma once
// The robot for the SLAM component tests: a node that steps vantage::sim on the node clock
// along a fixed drive pattern and publishes what a robot driver would: scan (sensor data QoS),
// /tf odom -> base_link from the (drifting) odometry at every odometry sample and /tf_static
// base_link -> laser. It keeps the ground truth of every sample for the checks.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/component_loader.hpp>
#include <vantage/context.hpp>
#include <vantage/node.hpp>
#include <vantage/sim/simulation.hpp>
#include <vantage/tf/transform_broadcaster.hpp>

#include <sensor_msgs/msg/laser_scan.hpp>

namespace vantage::mapping::testing {

using Parameters = std::vector<std::pair<std::string, ParameterValue>>;

/// Everything in this process: no DDS.
std::shared_ptr<Context> make_context();
/// A node on simulated time (driven by a SimulationExecutor).
NodeOptions sim_node_options(const std::shared_ptr<Context>& context,
                             const Parameters& parameters = {});
/// A component made by class name from this build tree's plugins, as a container makes it.
/// Configuration errors are returned in `errors` (the node is returned anyway).
std::unique_ptr<Node> make_component(const std::string& class_name,
                                     const std::shared_ptr<Context>& context,
                                     const Parameters& parameters,
                                     std::vector<std::string>* errors = nullptr);
/// An empty folder under the temporary directory.
std::filesystem::path fresh_folder(const std::string& name);

/// An 8 m x 6 m room (inner wall faces at 0.05 and 7.95 / 5.95 m) with a 2 m x 1 m pillar in
/// the middle (x 3..5, y 2.5..3.5); the robot starts at `start`.
sim::World pillar_room(const Pose2& start);

/// Start of the loop around the pillar, and the drive that goes round it (radius 1.8 m about
/// (4, 3), anticlockwise, 0.3 m/s) for `loop_s` seconds, then stands still.
inline constexpr Pose2 kLoopStart{4.0, 1.2, 0.0};
std::function<sim::VelocityCommand(double)> loop_drive(double loop_s);

struct FeedOptions {
  sim::SimulationOptions simulation;
  /// Velocity command as a function of node time in seconds.
  std::function<sim::VelocityCommand(double)> drive = [](double) { return sim::VelocityCommand{}; };
  Duration step = std::chrono::milliseconds(10);
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
};

/// Simulator options with the odometry drift of the defaults times `drift`.
sim::SimulationOptions drifting_simulation(double drift, std::uint64_t seed);

class SimFeed : public Node {
 public:
  SimFeed(const NodeOptions& options, sim::World world, FeedOptions feed);

  const sim::Simulation& simulation() const { return *sim_; }
  std::size_t scans_published() const { return scans_; }

 private:
  void step();

  FeedOptions feed_;
  std::optional<sim::Simulation> sim_;
  tf::TransformBroadcaster tf_;
  tf::StaticTransformBroadcaster tf_static_;
  std::shared_ptr<Publisher<sensor_msgs::msg::LaserScan>> scan_publisher_;
  std::shared_ptr<Timer> timer_;
  std::size_t scans_ = 0;
};

}  // namespace vantage::mapping::testing
