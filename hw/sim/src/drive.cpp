#include <cmath>
#include <limits>

#include <vantage/base/options.hpp>
#include <vantage/sim/drive.hpp>

namespace vantage::sim {

const options::Schema<DriveOptions>& DriveOptions::schema() {
  // The accelerations have no upper bound: an instantaneous speed change (1e6 m/s^2) makes the
  // motion one exact arc, which the drive tests rely on.
  constexpr double kUnbounded = std::numeric_limits<double>::infinity();
  static const options::Schema<DriveOptions> schema = [] {
    options::Schema<DriveOptions> s;
    s.add("radius", &DriveOptions::radius, {0.01, 2.0}, "m", "Robot disc radius")
        .add("body_height", &DriveOptions::body_height, {0.01, 5.0}, "m",
             "Objects whose base is below this height collide with the robot")
        .add("max_linear_speed", &DriveOptions::max_linear_speed, {0.01, 10.0}, "m/s",
             "Speed limit")
        .add("max_angular_speed", &DriveOptions::max_angular_speed, {0.01, 20.0}, "rad/s",
             "Turn rate limit")
        .add("max_linear_acceleration", &DriveOptions::max_linear_acceleration,
             {0.01, kUnbounded}, "m/s^2", "Acceleration and braking limit")
        .add("max_angular_acceleration", &DriveOptions::max_angular_acceleration,
             {0.01, kUnbounded}, "rad/s^2", "Angular acceleration limit")
        .add("cmd_vel_timeout", &DriveOptions::command_timeout, {0.01, 60.0},
             "Time without a cmd_vel after which the robot brakes to a stop")
        .add("physics_rate", &DriveOptions::physics_rate, {10.0, 10000.0}, "Hz",
             "Physics steps per second; also the rate of the component's timer");
    return s;
  }();
  return schema;
}

SimResult<void> DriveOptions::validate() const {
  if (auto e = schema().check_fields(*this)) return fail(SimError::kOption, "drive.{}", *e);
  return {};
}

const options::Schema<OdometryOptions>& OdometryOptions::schema() {
  static const options::Schema<OdometryOptions> schema = [] {
    options::Schema<OdometryOptions> s;
    s.add("rate", &OdometryOptions::rate, {1.0, 1000.0}, "Hz", "Odometry messages per second")
        .add("linear_noise", &OdometryOptions::linear_noise, {0.0, 1.0}, "m/sqrt(m)",
             "Drift of the travelled distance")
        .add("angular_noise", &OdometryOptions::angular_noise, {0.0, 1.0}, "rad/sqrt(rad)",
             "Drift of the turned angle")
        .add("angular_per_linear_noise", &OdometryOptions::angular_per_linear_noise, {0.0, 1.0},
             "rad/sqrt(m)", "Heading drift per travelled distance")
        .add("start_at_world_pose", &OdometryOptions::start_at_world_pose,
             "Start the odom frame at the start pose in the world frame (a map made from it is "
             "then in world coordinates, for evaluation) instead of at the robot");
    return s;
  }();
  return schema;
}

SimResult<void> OdometryOptions::validate() const {
  if (auto e = schema().check_fields(*this)) return fail(SimError::kOption, "odometry.{}", *e);
  return {};
}

Pose2 integrate_motion(const Pose2& pose, double linear, double angular, double dt) {
  const double dtheta = angular * dt;
  double dx, dy;
  if (std::abs(dtheta) < 1e-9) {
    dx = linear * dt;
    dy = 0.5 * linear * dt * dtheta;
  } else {
    const double r = linear / angular;
    dx = r * std::sin(dtheta);
    dy = r * (1.0 - std::cos(dtheta));
  }
  return pose * Pose2{dx, dy, dtheta};
}

}  // namespace vantage::sim
