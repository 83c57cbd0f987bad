#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/mapping/panorama_memory.hpp>

namespace vantage::mapping {

Result<MemoryComparison, PanoramaError> compare_memory(std::span<const Panorama> panoramas,
                                                       const VoxelComparisonOptions& options) {
  using E = PanoramaError;
  if (!(options.voxel_size >= 0.0) || !std::isfinite(options.voxel_size)) {
    return fail(E::kInvalidOptions, "memory comparison: voxel_size must be >= 0, got {}",
                options.voxel_size);
  }
  MemoryComparison out;
  out.panoramas = panoramas.size();
  std::vector<float> footprints;
  std::vector<Eigen::Vector3d> points;
  for (const Panorama& p : panoramas) {
    out.panorama_bytes += p.image_bytes();
    if (options.encode_png) {
      std::vector<std::uint8_t> buffer;
      cv::Mat bgr;
      cv::cvtColor(p.rgb, bgr, cv::COLOR_RGB2BGR);
      cv::imencode(".png", bgr, buffer, {cv::IMWRITE_PNG_COMPRESSION, 3});
      out.panorama_png_bytes += buffer.size();
      cv::imencode(".png", p.depth, buffer, {cv::IMWRITE_PNG_COMPRESSION, 3});
      out.panorama_png_bytes += buffer.size();
    }
    const CylindricalProjection& proj = p.projection;
    for (int r = 0; r < proj.rows; ++r) {
      const auto* depth = p.depth.ptr<std::uint16_t>(r);
      const double h = proj.height(r);
      const double stretch = std::sqrt(1.0 + h * h);  // 3D range per unit cylinder distance
      for (int c = 0; c < proj.columns; ++c) {
        if (depth[c] == 0) continue;
        const double rho = depth[c] * 1e-3;
        footprints.push_back(static_cast<float>(rho * stretch * proj.step()));
        points.push_back(p.pose * (proj.ray(c, r) * rho));
      }
    }
  }
  out.pixels = points.size();
  if (points.empty()) {
    return fail(E::kNoFrames, "memory comparison: the panoramas have no pixel with depth");
  }
  out.voxel_size = options.voxel_size;
  if (out.voxel_size == 0.0) {
    const auto middle = footprints.begin() + static_cast<std::ptrdiff_t>(footprints.size() / 2);
    std::nth_element(footprints.begin(), middle, footprints.end());
    out.voxel_size = *middle;
  }
  for (const Eigen::Vector3d& p : points) out.bounds.extend(p);

  const double v = out.voxel_size;
  const Eigen::Vector3d lo = (out.bounds.min() / v).array().floor();
  const Eigen::Vector3d hi = (out.bounds.max() / v).array().floor();
  const Eigen::Vector3d counts = hi - lo + Eigen::Vector3d::Ones();
  constexpr double kAxisLimit = 1 << 21;  // voxel keys pack 21 bits per axis
  if (counts.maxCoeff() >= kAxisLimit) {
    return fail(E::kInvalidOptions,
                "memory comparison: voxels of {} m over an extent of {:.1f} m are too many", v,
                (out.bounds.max() - out.bounds.min()).maxCoeff());
  }
  out.dense_voxels = static_cast<std::size_t>(counts.x()) * static_cast<std::size_t>(counts.y()) *
                     static_cast<std::size_t>(counts.z());
  out.dense_bytes = out.dense_voxels * options.dense_voxel_bytes;

  std::vector<std::uint64_t> keys;
  keys.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d k = (p / v).array().floor().matrix() - lo;
    keys.push_back((static_cast<std::uint64_t>(k.x()) << 42) |
                   (static_cast<std::uint64_t>(k.y()) << 21) | static_cast<std::uint64_t>(k.z()));
  }
  std::sort(keys.begin(), keys.end());
  out.occupied_voxels =
      static_cast<std::size_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
  out.sparse_bytes = out.occupied_voxels * options.sparse_voxel_bytes;
  return out;
}

}  // namespace vantage::mapping
