#pragma once
// Pinhole intrinsics of an undistorted camera, in the optical frame convention (z forward,
// x right, y down; REP 103). Pixel (u, v) has its centre at integer coordinates.

#include <cmath>

#include <Eigen/Core>

namespace vantage {

struct PinholeCamera {
  int width = 0;    ///< pixels
  int height = 0;   ///< pixels
  double fx = 0.0;  ///< focal lengths, pixels
  double fy = 0.0;
  double cx = 0.0;  ///< principal point, pixels
  double cy = 0.0;

  /// Intrinsics for a horizontal and vertical field of view (radians), centred principal point.
  static PinholeCamera from_fov(int width, int height, double hfov, double vfov) {
    PinholeCamera c;
    c.width = width;
    c.height = height;
    c.fx = 0.5 * width / std::tan(0.5 * hfov);
    c.fy = 0.5 * height / std::tan(0.5 * vfov);
    c.cx = 0.5 * (width - 1);
    c.cy = 0.5 * (height - 1);
    return c;
  }

  /// The point at depth z (metres along the optical axis) seen at pixel (u, v).
  Eigen::Vector3d unproject(double u, double v, double z) const {
    return {(u - cx) * z / fx, (v - cy) * z / fy, z};
  }
  /// Pixel coordinates of a point in the optical frame (z > 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p) const {
    return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  }
};

}  // namespace vantage
