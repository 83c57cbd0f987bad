#include <cmath>

#include <vantage/slam/motion_model.hpp>

namespace vantage::slam {
namespace {

// Conditioning of the Gaussian approximation (GMapping's MotionModel::gaussianApproximation).
constexpr double kLinearConditioning = 0.01;    // m^2
constexpr double kAngularConditioning = 0.001;  // rad^2

}  // namespace

Eigen::Vector3d MotionModel::increment_std(const Pose2& d) const {
  const double sxy = 0.3 * noise_.srr;
  const double dx = std::abs(d.x), dy = std::abs(d.y), dt = std::abs(d.yaw);
  return {noise_.srr * dx + noise_.str * dt + sxy * dy,
          noise_.srr * dy + noise_.str * dt + sxy * dx,
          noise_.stt * dt + noise_.srt * std::hypot(d.x, d.y)};
}

Pose2 MotionModel::sample(const Pose2& pose, const Pose2& delta, std::mt19937_64& rng) const {
  const Eigen::Vector3d sd = increment_std(delta);
  std::normal_distribution<double> normal(0.0, 1.0);
  Pose2 noisy = delta;
  noisy.x += sd.x() * normal(rng);
  noisy.y += sd.y() * normal(rng);
  noisy.yaw = normalize_angle(noisy.yaw + sd.z() * normal(rng));
  return pose * noisy;
}

double MotionModel::log_density(const Pose2& pose, const Pose2& delta,
                                const Pose2& candidate) const {
  const Eigen::Vector3d sd = increment_std(delta);
  const Pose2 actual = relative(pose, candidate);
  const double ex = actual.x - delta.x;
  const double ey = actual.y - delta.y;
  const double et = angle_diff(actual.yaw, delta.yaw);
  const double vx = sd.x() * sd.x() + kLinearConditioning;
  const double vy = sd.y() * sd.y() + kLinearConditioning;
  const double vt = sd.z() * sd.z() + kAngularConditioning;
  return -0.5 * (ex * ex / vx + ey * ey / vy + et * et / vt);
}

}  // namespace vantage::slam
