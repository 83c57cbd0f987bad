#pragma once
// Messages of the simulated robot, built from vantage::sim samples: what SimWorld publishes,
// for the component and for tests that stand in for it. Stamps are given (the component adds
// its time offset); frames are the component's parameters. Target vantage::hw_messages.

#include <cstdint>
#include <string>
#include <vector>

#include <vantage/base/time.hpp>
#include <vantage/sim/camera.hpp>
#include <vantage/sim/laser.hpp>
#include <vantage/sim/simulation.hpp>
#include <vantage/sim/world.hpp>

#include <geometry_msgs/msg/transform_stamped.hpp>
#include <nav_msgs/msg/odometry.hpp>
#include <vantage_msgs/msg/collision.hpp>
#include <vantage_msgs/msg/objects_in_view.hpp>
#include <vision_msgs/msg/detection3_d_array.hpp>

namespace vantage::hw {

/// Odometry as the base measures it: odom <- base_link with the drift covariance of the
/// sample, velocities in base_link with their variances. The robot is planar: z, roll and
/// pitch are exact (variance 0).
nav_msgs::msg::Odometry odometry_message(const sim::OdometrySample& sample, Time stamp,
                                         const std::string& odom_frame,
                                         const std::string& base_frame);

/// The true pose world <- base_link and the true velocities (evaluation only), covariance 0.
nav_msgs::msg::Odometry ground_truth_message(const sim::OdometrySample& sample, Time stamp,
                                             const std::string& world_frame,
                                             const std::string& base_frame);

/// The ground truth of one camera frame: each object in view with its boxes in pixels, the
/// unoccluded fraction, distance, viewing angle (NaN without a recognisable side) and its box
/// in the world (centre at mid height).
vantage_msgs::msg::ObjectsInView objects_in_view_message(const sim::World& world,
                                                         const std::vector<sim::ObjectView>& views,
                                                         Time stamp,
                                                         const std::string& camera_frame);

/// Every object of the world's placement that has a class: class_id = its COCO class (score
/// 1), id = its name, bbox = its box in the world frame (centre at mid height, yaw about z,
/// size x, y, height; a cylinder's box is 2r x 2r). Clutter (class "") is left out.
vision_msgs::msg::Detection3DArray world_objects_message(const sim::World& world, Time stamp,
                                                         const std::string& world_frame);

/// A collision: where the robot stopped (world frame), the obstacle's name ("wall" for a map
/// cell) and the number of collisions so far.
vantage_msgs::msg::Collision collision_message(const sim::World& world,
                                               const sim::CollisionEvent& event, Time stamp,
                                               std::uint32_t total, const std::string& world_frame);

struct MountFrames {
  std::string base = "base_link";
  std::string laser = "laser";
  std::string camera_link = "camera_link";
  std::string camera_optical = "camera_rgb_optical_frame";
};

/// The static mounts: base -> laser, base -> camera_link (the sensor's position and yaw) and
/// camera_link -> camera optical frame (z forward, x right, y down: the REP-103 optical
/// rotation).
std::vector<geometry_msgs::msg::TransformStamped> mount_transforms(const sim::SensorMount& laser,
                                                                   const sim::SensorMount& camera,
                                                                   const MountFrames& frames,
                                                                   Time stamp);

}  // namespace vantage::hw
