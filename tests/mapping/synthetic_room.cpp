#include "synthetic_room.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace vantage::mapping::testing {

double BoxRoom::exit(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, int* face) const {
  double best = std::numeric_limits<double>::infinity();
  int best_face = -1;
  for (int axis = 0; axis < 3; ++axis) {
    if (dir[axis] == 0.0) continue;
    const double plane = dir[axis] > 0 ? max[axis] : min[axis];
    const double t = (plane - o[axis]) / dir[axis];
    if (t > 0 && t < best) {
      best = t;
      best_face = 2 * axis + (dir[axis] > 0 ? 1 : 0);
    }
  }
  if (face != nullptr) *face = best_face;
  return best;
}

double BoxRoom::distance_to_surface(const Eigen::Vector3d& p) const {
  double d = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    d = std::min({d, std::abs(p[axis] - min[axis]), std::abs(p[axis] - max[axis])});
  }
  return d;
}

int BoxRoom::nearest_face(const Eigen::Vector3d& p) const {
  double d = std::numeric_limits<double>::infinity();
  int face = 0;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(p[axis] - min[axis]) < d) {
      d = std::abs(p[axis] - min[axis]);
      face = 2 * axis;
    }
    if (std::abs(p[axis] - max[axis]) < d) {
      d = std::abs(p[axis] - max[axis]);
      face = 2 * axis + 1;
    }
  }
  return face;
}

Eigen::Isometry3d camera_pose(const Eigen::Vector2d& base, double yaw, double forward,
                              double height) {
  Eigen::Matrix3d base_from_optical;
  // optical x = -base y, optical y = -base z, optical z = base x
  base_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d map_from_base =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = map_from_base * base_from_optical;
  pose.translation() =
      Eigen::Vector3d(base.x(), base.y(), height) + map_from_base * Eigen::Vector3d(forward, 0, 0);
  return pose;
}

RgbdFrame render(const BoxRoom& room, const PinholeCamera& camera, const Eigen::Isometry3d& pose,
                 Time stamp) {
  RgbdFrame f;
  f.stamp = stamp;
  f.camera_pose = pose;
  f.depth = cv::Mat(camera.height, camera.width, CV_16UC1, cv::Scalar::all(0));
  f.rgb = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar::all(0));
  const Eigen::Vector3d o = pose.translation();
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      // The optical ray has z = 1, so the exit parameter is the depth along the optical axis.
      const Eigen::Vector3d dir = pose.linear() * camera.unproject(u, v, 1.0);
      int face = -1;
      const double z = room.exit(o, dir, &face);
      f.depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z * 1000.0));
      f.rgb.at<cv::Vec3b>(v, u) = room.colours[static_cast<std::size_t>(face)];
    }
  }
  return f;
}

std::vector<RgbdFrame> spin(const BoxRoom& room, const PinholeCamera& camera,
                            const Eigen::Vector2d& base, double forward, double height, int count) {
  std::vector<RgbdFrame> frames;
  for (int k = 0; k < count; ++k) {
    const double yaw = 2.0 * std::numbers::pi * k / count;
    frames.push_back(render(room, camera, camera_pose(base, yaw, forward, height),
                            Time::from_seconds(100.0 + 0.1 * k)));
  }
  return frames;
}

}  // namespace vantage::mapping::testing
