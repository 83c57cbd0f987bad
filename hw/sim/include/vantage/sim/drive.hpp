#pragma once
// The differential-drive base: velocity commands in base_link (m/s forward, rad/s
// counter-clockwise), limited in speed and acceleration, stopped after a command timeout and by
// collisions (a physics step whose motion would make the robot's disc overlap a wall or an
// object is not taken: the robot stops dead and the collision is counted once per contact);
// odometry with seeded random-walk drift. Defaults: the Scarab platform.

#include <chrono>
#include <cstdint>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/time.hpp>
#include <vantage/sim/error.hpp>

namespace vantage::sim {

struct VelocityCommand {
  double linear = 0.0;   ///< m/s along base_link x
  double angular = 0.0;  ///< rad/s about base_link z
  bool operator==(const VelocityCommand&) const = default;
};

struct DriveOptions {
  double radius = 0.2;                    ///< robot disc, metres
  double body_height = 0.5;               ///< objects with their base below this collide, metres
  double max_linear_speed = 0.5;          ///< m/s
  double max_angular_speed = 1.5;         ///< rad/s
  double max_linear_acceleration = 1.0;   ///< m/s^2 (also used to brake)
  double max_angular_acceleration = 3.0;  ///< rad/s^2
  /// No command for this long: brake to a stop (at max_linear/angular_acceleration).
  Duration command_timeout = std::chrono::milliseconds(500);
  double physics_rate = 200.0;  ///< Hz; velocities are constant within a physics step

  /// The options as the component exposes them ("radius", "cmd_vel_timeout", ...), with ranges.
  static const options::Schema<DriveOptions>& schema();
  SimResult<void> validate() const;
};

/// Odometry drift: per physics step the travelled distance d (m) and turned angle a (rad) get
/// zero-mean Gaussian errors with variances linear_noise^2 * |d| and
/// angular_noise^2 * |a| + angular_per_linear_noise^2 * |d| (a random walk: the error grows with
/// the square root of the path, whatever the step size). All zero: perfect odometry.
struct OdometryOptions {
  double rate = 50.0;                      ///< Hz of odometry samples
  double linear_noise = 0.01;              ///< m / sqrt(m)
  double angular_noise = 0.02;             ///< rad / sqrt(rad)
  double angular_per_linear_noise = 0.01;  ///< rad / sqrt(m)
  /// The odom frame starts at the robot's start pose in the world frame instead of at the
  /// robot (odometry then reads the start pose at first). A SLAM whose map frame starts at the
  /// odom frame, as gmapping's does, then maps in the world frame, which makes its map, its
  /// poses and its objects directly comparable with the world's ground truth.
  bool start_at_world_pose = false;

  static const options::Schema<OdometryOptions>& schema();
  SimResult<void> validate() const;
};

/// Pose after moving at constant (linear, angular) velocity for dt seconds (exact arc).
Pose2 integrate_motion(const Pose2& pose, double linear, double angular, double dt);

}  // namespace vantage::sim
