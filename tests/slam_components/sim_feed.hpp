#pragma once
// The robot for the SLAM component tests: SimWorld (from its plugin, see
// ../mapping_components/sim_robot.hpp) in a room with a pillar, driven along a fixed pattern;
// it publishes scan, /tf odom -> base_link from the (drifting) odometry and /tf_static
// base_link -> laser. The test keeps the world, and the probe the ground truth and the odometry
// for the checks. Plus the helpers of the tests: contexts, nodes on simulated time, components
// made by class name.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/component_loader.hpp>
#include <vantage/context.hpp>
#include <vantage/node.hpp>

#include "../mapping_components/sim_robot.hpp"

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

/// The robot of a SLAM test: SimWorld with the odometry drift of its defaults times `drift`,
/// odom starting at the robot (SLAM's map frame is the odom frame at the first scan), not
/// localised (SLAM publishes map -> odom), driven by `drive`.
SimRobotOptions drifting_robot(double drift, std::uint64_t seed,
                               std::function<sim::VelocityCommand(double)> drive);

}  // namespace vantage::mapping::testing
