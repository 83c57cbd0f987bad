#pragma once
// Planar rigid transforms. A Pose2 {x, y, yaw} in frame F is the transform F <- body:
// metres and radians, yaw counter-clockwise from the frame's x axis (REP 103).

#include <cmath>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vantage {

/// Wraps an angle to [-pi, pi).
inline double normalize_angle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - std::numbers::pi;
}

/// Smallest signed difference a - b, wrapped to [-pi, pi).
inline double angle_diff(double a, double b) { return normalize_angle(a - b); }

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  Eigen::Vector2d translation() const { return {x, y}; }

  /// this * other: `other` expressed in this pose's body frame, brought into this pose's frame.
  Pose2 operator*(const Pose2& other) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * other.x - s * other.y, y + s * other.x + c * other.y,
            normalize_angle(yaw + other.yaw)};
  }

  Pose2 inverse() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {-c * x - s * y, s * x - c * y, normalize_angle(-yaw)};
  }

  /// A point in the body frame, expressed in this pose's frame.
  Eigen::Vector2d transform(const Eigen::Vector2d& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
  }

  /// The 3D transform with z = 0 and rotation about z.
  Eigen::Isometry3d to_isometry3() const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(x, y, 0.0);
    t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return t;
  }

  /// Projects a 3D transform onto the plane (x, y and the yaw of its rotation).
  static Pose2 from_isometry3(const Eigen::Isometry3d& t) {
    const Eigen::Vector3d x_axis = t.linear() * Eigen::Vector3d::UnitX();
    return {t.translation().x(), t.translation().y(), std::atan2(x_axis.y(), x_axis.x())};
  }
};

/// Relative motion from `from` to `to`, in the body frame of `from` (from^-1 * to).
inline Pose2 relative(const Pose2& from, const Pose2& to) { return from.inverse() * to; }

}  // namespace vantage
