#pragma once
// Renders one camera view of a world into image files a person can look at.

#include <cstdint>
#include <filesystem>
#include <vector>

#include <vantage/base/pose2.hpp>
#include <vantage/sim/camera.hpp>
#include <vantage/sim/world.hpp>

namespace vantage::sim {

struct RenderedFiles {
  std::filesystem::path rgb;           ///< rgb.png (8-bit colour)
  std::filesystem::path depth;         ///< depth.png (16-bit, millimetres, 0 = no return)
  std::filesystem::path depth_colour;  ///< depth_colour.png (colour map, black = no return)
  std::filesystem::path ground_truth;  ///< ground_truth.yaml (objects in view)
  RgbdImage image;
};

/// Renders the view of a robot at base_pose (world frame) and writes the files into `folder`
/// (created if missing). `seed` selects the noise.
SimResult<RenderedFiles> render_to_folder(const World& world, const Pose2& base_pose,
                                          const CameraOptions& options,
                                          const std::filesystem::path& folder,
                                          std::uint64_t seed = 1);

/// Colour map of a depth image (CV_16UC1 mm): near red to far blue over [min_mm, max_mm],
/// no return black. Returns CV_8UC3 in B, G, R order (for cv::imwrite).
cv::Mat colourise_depth(const cv::Mat& depth, int min_mm, int max_mm);

}  // namespace vantage::sim
