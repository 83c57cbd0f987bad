#pragma once
// What the exploration mission needs to know of its RGB-D camera: the horizontal field of view
// and the depth range it measures. One description serves the simulator (what it renders), the
// angle-grid mapper (what a panorama's depth says) and the planners (what a panorama they plan
// would see); in a composition these are the parameters camera.hfov, camera.depth_min and
// camera.depth_max, given once under `parameters:` for every component.
//
// Defaults: the ASUS Xtion Pro Live (58 x 45 degrees, depth 0.8-3.5 m by its data sheet).

#include <numbers>

#include <vantage/base/options_fwd.hpp>

namespace vantage {

struct DepthCameraSpec {
  double hfov = 58.0 * std::numbers::pi / 180.0;  ///< radians
  double depth_min = 0.8;                         ///< metres along the optical axis
  double depth_max = 3.5;                         ///< metres along the optical axis

  /// How many of a capture's frames see a direction on average: frames * hfov / 2 pi, at
  /// least 1 (a panorama stitched from frames taken every 5 degrees sees each direction
  /// about 11.6 times with this camera).
  double views_per_direction(int frames) const {
    const double v = frames * hfov / (2.0 * std::numbers::pi);
    return v < 1.0 ? 1.0 : v;
  }

  /// hfov, depth_min and depth_max with their ranges; the check wants depth_min < depth_max.
  /// Components bind it under "camera." (camera.depth_min ...).
  static const options::Schema<DepthCameraSpec>& schema();
};

}  // namespace vantage
