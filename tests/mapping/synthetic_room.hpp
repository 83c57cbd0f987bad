#pragma once
// An axis-aligned box room rendered analytically by a pinhole RGB-D camera: the test world for
// panoramas and the 3D map. Faces: 0 = -x wall, 1 = +x, 2 = -y, 3 = +y, 4 = floor, 5 = ceiling.

#include <array>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vantage/base/camera_model.hpp>
#include <vantage/base/time.hpp>
#include <vantage/mapping/panorama.hpp>

namespace vantage::mapping::testing {

struct BoxRoom {
  Eigen::Vector3d min{-2.5, -1.8, 0.0};  ///< metres, map frame
  Eigen::Vector3d max{3.5, 2.2, 2.6};
  std::array<cv::Vec3b, 6> colours{{{200, 40, 40},
                                    {40, 200, 40},
                                    {40, 40, 200},
                                    {200, 200, 40},
                                    {120, 120, 120},
                                    {240, 240, 240}}};

  /// Parameter t at which o + t * dir leaves the room (o inside), and the face it crosses.
  double exit(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, int* face = nullptr) const;
  /// Distance of a point to the nearest face plane (metres).
  double distance_to_surface(const Eigen::Vector3d& p) const;
  /// The face nearest to a point.
  int nearest_face(const Eigen::Vector3d& p) const;
};

/// map <- optical frame of a camera mounted `forward` metres ahead of the base's rotation axis
/// at `height`, looking along the base's heading `yaw` (level).
Eigen::Isometry3d camera_pose(const Eigen::Vector2d& base, double yaw, double forward,
                              double height);

/// Depth (mm along the optical axis) and colour of the room seen from `pose`.
RgbdFrame render(const BoxRoom& room, const PinholeCamera& camera, const Eigen::Isometry3d& pose,
                 Time stamp);

/// `count` frames of one turn in place (yaw 2 pi k / count), 0.1 s apart.
std::vector<RgbdFrame> spin(const BoxRoom& room, const PinholeCamera& camera,
                            const Eigen::Vector2d& base, double forward, double height, int count);

}  // namespace vantage::mapping::testing
