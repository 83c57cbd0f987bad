#pragma once
// Analytic RGB-D views of box objects on a floor, for fusion tests: exact depth by ray-box and
// ray-plane intersection, detections as the projected bounding boxes.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vantage/base/camera_model.hpp>
#include <vantage/perception/detection.hpp>
#include <vantage/perception/objects.hpp>

namespace vantage::perception::testing {

/// map <- camera optical frame (z forward, x right, y down) for a camera at (x, y, height)
/// looking horizontally along `yaw`.
inline Eigen::Isometry3d camera_pose(double x, double y, double height, double yaw) {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(std::sin(yaw), -std::cos(yaw), 0.0);  // right
  r.col(1) = Eigen::Vector3d(0.0, 0.0, -1.0);                      // down
  r.col(2) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);   // forward
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(x, y, height);
  return t;
}

/// Parameter t of the first hit of o + t d with an axis-aligned box (yaw ignored), if any.
inline std::optional<double> hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                     const Box3& box) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double lo = box.center[i] - 0.5 * box.size[i];
    const double hi = box.center[i] + 0.5 * box.size[i];
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < lo || o[i] > hi) return std::nullopt;
      continue;
    }
    double a = (lo - o[i]) / d[i], b = (hi - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) return std::nullopt;
  return t0;
}

/// Depth (CV_16UC1, mm along the optical axis) of boxes standing on the floor z = 0.
inline cv::Mat render_depth(const PinholeCamera& camera, const Eigen::Isometry3d& pose,
                            const std::vector<Box3>& boxes, double max_depth = 8.0) {
  cv::Mat depth(camera.height, camera.width, CV_16UC1, cv::Scalar(0));
  const Eigen::Vector3d o = pose.translation();
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d d = pose.linear() * camera.unproject(u, v, 1.0);  // t = depth
      double t = std::numeric_limits<double>::infinity();
      if (d.z() < 0.0) t = -o.z() / d.z();
      for (const Box3& b : boxes) {
        if (auto hit = hit_box(o, d, b)) t = std::min(t, *hit);
      }
      if (t <= max_depth)
        depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(t * 1000.0));
    }
  }
  return depth;
}

/// The detection of a box: the bounding box of its projected corners (all must be in front).
inline Detection box_detection(const PinholeCamera& camera, const Eigen::Isometry3d& pose,
                               const Box3& box, const std::string& class_name) {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  const Eigen::Isometry3d inv = pose.inverse();
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner =
        box.center + 0.5 * Eigen::Vector3d((i & 1 ? 1 : -1) * box.size.x(),
                                           (i & 2 ? 1 : -1) * box.size.y(),
                                           (i & 4 ? 1 : -1) * box.size.z());
    const Eigen::Vector2d px = camera.project(inv * corner);
    // Pixel centres are at integers; box edges half a pixel out.
    x0 = std::min(x0, px.x() + 0.5);
    y0 = std::min(y0, px.y() + 0.5);
    x1 = std::max(x1, px.x() + 0.5);
    y1 = std::max(y1, px.y() + 0.5);
  }
  x0 = std::clamp(x0, 0.0, static_cast<double>(camera.width));
  x1 = std::clamp(x1, 0.0, static_cast<double>(camera.width));
  y0 = std::clamp(y0, 0.0, static_cast<double>(camera.height));
  y1 = std::clamp(y1, 0.0, static_cast<double>(camera.height));
  Detection d;
  d.box = {x0, y0, x1 - x0, y1 - y0};
  d.class_name = class_name;
  d.score = 0.9;
  return d;
}

}  // namespace vantage::perception::testing
