#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/base/options.hpp>
#include <vantage/mapping/panorama_memory.hpp>

namespace vantage::mapping {

const options::Schema<VoxelComparisonOptions>& VoxelComparisonOptions::schema() {
  using O = VoxelComparisonOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> s;
    s.add("voxel_size", &O::voxel_size, {0.0, 10.0}, "m",
          "Voxel edge of the comparison grid; 0 = the panoramas' own detail")
        .add("encode_png", &O::encode_png, "Also count the PNG-encoded panorama bytes");
    return s;
  }();
  return s;
}

std::size_t png_bytes(const Panorama& panorama) {
  std::vector<std::uint8_t> buffer;
  cv::Mat bgr;
  cv::cvtColor(panorama.rgb, bgr, cv::COLOR_RGB2BGR);
  cv::imencode(".png", bgr, buffer, {cv::IMWRITE_PNG_COMPRESSION, 3});
  std::size_t bytes = buffer.size();
  cv::imencode(".png", panorama.depth, buffer, {cv::IMWRITE_PNG_COMPRESSION, 3});
  return bytes + buffer.size();
}

Result<MemoryComparison, PanoramaError> compare_memory(std::span<const Panorama> panoramas,
                                                       const VoxelComparisonOptions& options) {
  using E = PanoramaError;
  if (!(options.voxel_size >= 0.0) || !std::isfinite(options.voxel_size)) {
    return fail(E::kInvalidOptions, "memory comparison: voxel_size must be >= 0, got {}",
                options.voxel_size);
  }
  MemoryComparison out;
  out.panoramas = panoramas.size();
  // Two passes over the pixels (bounds and footprints, then voxel keys) instead of keeping every
  // point: a mission's panoramas have tens of millions of pixels.
  const auto for_each_point = [&](auto&& visit) {
    for (const Panorama& p : panoramas) {
      const CylindricalProjection& proj = p.projection;
      for (int r = 0; r < proj.rows; ++r) {
        const auto* depth = p.depth.ptr<std::uint16_t>(r);
        const double h = proj.height(r);
        const double stretch = std::sqrt(1.0 + h * h);  // 3D range per unit cylinder distance
        for (int c = 0; c < proj.columns; ++c) {
          if (depth[c] == 0) continue;
          const double rho = depth[c] * 1e-3;
          visit(p.pose * (proj.ray(c, r) * rho), rho * stretch * proj.step());
        }
      }
    }
  };
  for (const Panorama& p : panoramas) {
    out.panorama_bytes += p.image_bytes();
    if (options.encode_png) out.panorama_png_bytes += png_bytes(p);
  }
  std::vector<float> footprints;
  for_each_point([&](const Eigen::Vector3d& point, double footprint) {
    out.bounds.extend(point);
    if (options.voxel_size == 0.0) footprints.push_back(static_cast<float>(footprint));
    ++out.pixels;
  });
  if (out.pixels == 0) {
    return fail(E::kNoFrames, "memory comparison: the panoramas have no pixel with depth");
  }
  out.voxel_size = options.voxel_size;
  if (out.voxel_size == 0.0) {
    const auto middle = footprints.begin() + static_cast<std::ptrdiff_t>(footprints.size() / 2);
    std::nth_element(footprints.begin(), middle, footprints.end());
    out.voxel_size = *middle;
    footprints = {};
  }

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
  keys.reserve(out.pixels);
  for_each_point([&](const Eigen::Vector3d& point, double) {
    const Eigen::Vector3d k = (point / v).array().floor().matrix() - lo;
    keys.push_back((static_cast<std::uint64_t>(k.x()) << 42) |
                   (static_cast<std::uint64_t>(k.y()) << 21) | static_cast<std::uint64_t>(k.z()));
  });
  std::sort(keys.begin(), keys.end());
  out.occupied_voxels =
      static_cast<std::size_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
  out.sparse_bytes = out.occupied_voxels * options.sparse_voxel_bytes;
  return out;
}

}  // namespace vantage::mapping
