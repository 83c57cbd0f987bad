#include <cmath>

#include <vantage/sim/drive.hpp>

namespace vantage::sim {

SimResult<void> DriveOptions::validate() const {
  if (!(radius > 0.0 && radius <= 2.0)) {
    return fail(SimError::kOption, "drive.radius must be in (0, 2] m, got {}", radius);
  }
  if (!(body_height > 0.0)) {
    return fail(SimError::kOption, "drive.body_height must be positive, got {}", body_height);
  }
  if (!(max_linear_speed > 0.0) || !(max_angular_speed > 0.0)) {
    return fail(SimError::kOption, "drive speed limits must be positive (got {} m/s, {} rad/s)",
                max_linear_speed, max_angular_speed);
  }
  if (!(max_linear_acceleration > 0.0) || !(max_angular_acceleration > 0.0)) {
    return fail(SimError::kOption, "drive acceleration limits must be positive (got {}, {})",
                max_linear_acceleration, max_angular_acceleration);
  }
  if (command_timeout <= Duration::zero()) {
    return fail(SimError::kOption, "drive.command_timeout must be positive");
  }
  if (!(physics_rate >= 10.0 && physics_rate <= 10000.0)) {
    return fail(SimError::kOption, "drive.physics_rate must be in [10, 10000] Hz, got {}",
                physics_rate);
  }
  return {};
}

SimResult<void> OdometryOptions::validate() const {
  if (!(rate > 0.0 && rate <= 1000.0)) {
    return fail(SimError::kOption, "odometry.rate must be in (0, 1000] Hz, got {}", rate);
  }
  if (!(linear_noise >= 0.0) || !(angular_noise >= 0.0) || !(angular_per_linear_noise >= 0.0)) {
    return fail(SimError::kOption, "odometry noise coefficients must be >= 0");
  }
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
