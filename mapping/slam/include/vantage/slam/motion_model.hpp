#pragma once
// GMapping's odometry motion model: an odometry increment (the motion between two odometry
// poses, in the robot frame at the first) perturbed by Gaussian noise whose standard deviations
// grow linearly with the travelled distance and the rotation (see SlamOptions for the formula).

#include <random>

#include <Eigen/Core>

#include <vantage/base/pose2.hpp>

namespace vantage::slam {

struct MotionNoise {
  double srr = 0.1;
  double srt = 0.2;
  double str = 0.1;
  double stt = 0.2;
};

class MotionModel {
 public:
  explicit MotionModel(const MotionNoise& noise) : noise_(noise) {}

  /// Standard deviations (x, y metres, theta radians) of the increment `delta`.
  Eigen::Vector3d increment_std(const Pose2& delta) const;
  /// `pose` moved by `delta` with sampled noise.
  Pose2 sample(const Pose2& pose, const Pose2& delta, std::mt19937_64& rng) const;
  /// Log density (up to a constant) of reaching `candidate` from `pose` given the odometry
  /// increment `delta`: a Gaussian on the increment error in the frame of `pose`, with the
  /// variances of increment_std plus a conditioning floor (0.01 m^2, 0.001 rad^2, as GMapping's
  /// Gaussian approximation of the motion model).
  double log_density(const Pose2& pose, const Pose2& delta, const Pose2& candidate) const;

 private:
  MotionNoise noise_;
};

}  // namespace vantage::slam
