#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include <Eigen/Geometry>

#include <vantage/base/options.hpp>
#include <vantage/slam/depth_to_scan.hpp>

namespace vantage::slam {
namespace {

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0));
}

// depthimage_to_laserscan's rule for merging a candidate range into a beam.
bool use_point(float candidate, float current, double range_min, double range_max) {
  const bool candidate_finite = std::isfinite(candidate);
  const bool current_finite = std::isfinite(current);
  if (!candidate_finite && !current_finite) return !std::isnan(candidate);  // +-inf beats NaN
  if (!(range_min <= candidate && candidate <= range_max)) return false;
  if (!current_finite) return true;
  return candidate < current;
}

template <typename T>
void fill(const cv::Mat& depth, const PinholeCamera& camera, int scan_height, PlanarScan& scan) {
  const int offset = static_cast<int>(camera.cy - scan_height / 2);
  const int beams = static_cast<int>(scan.ranges.size());
  for (int v = offset; v < offset + scan_height; ++v) {
    const T* row = depth.ptr<T>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const T raw = row[u];
      double z;
      bool valid;
      if constexpr (std::is_same_v<T, std::uint16_t>) {
        valid = raw != 0;
        z = raw * 0.001;
      } else {
        valid = std::isfinite(raw);
        z = raw;
      }
      const double th = -std::atan2((u - camera.cx) / camera.fx, 1.0);
      const int index =
          std::clamp(static_cast<int>((th - scan.angle_min) / scan.angle_increment), 0, beams - 1);
      // An invalid 16-bit depth is 0 m (rejected by range_min); an invalid float passes through
      // as NaN or +-inf.
      const double r = valid ? std::hypot((u - camera.cx) * z / camera.fx, z) : z;
      const auto candidate = static_cast<float>(r);
      float& current = scan.ranges[static_cast<std::size_t>(index)];
      if (use_point(candidate, current, scan.range_min, scan.range_max)) current = candidate;
    }
  }
}

}  // namespace

const options::Schema<DepthToScanOptions>& DepthToScanOptions::schema() {
  using O = DepthToScanOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> s;
    s.add("scan_height", &O::scan_height, {1, 10000}, "",
          "Image rows used for the scan, centred on the principal point")
        .add("scan_time", &O::scan_time, {0.0, 10.0}, "s",
             "Seconds between scans (LaserScan.scan_time)")
        .add("range_min", &O::range_min, {0.0, 1000.0}, "m", "Shortest range kept")
        .add("range_max", &O::range_max, {0.0, 1000.0}, "m", "Longest range kept")
        .add("output_frame", &O::output_frame,
             "Frame of the scan: at the optical centre, x along the optical axis, z up");
    return s;
  }();
  return s;
}

Result<void, DepthToScanError> DepthToScanOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(DepthToScanError::kInvalidOptions, "depth_to_scan: {}", *e);
  }
  if (!(range_max > range_min)) {
    return fail(DepthToScanError::kInvalidOptions,
                "depth_to_scan: need 0 <= range_min < range_max (finite), got [{}, {}]", range_min,
                range_max);
  }
  if (output_frame.empty()) {
    return fail(DepthToScanError::kInvalidOptions, "depth_to_scan: output_frame is empty");
  }
  return {};
}

Result<DepthToScan, DepthToScanError> DepthToScan::create(const DepthToScanOptions& options) {
  if (auto valid = options.validate(); !valid) return std::unexpected(valid.error());
  return DepthToScan(options);
}

Result<DepthScan, DepthToScanError> DepthToScan::convert(const cv::Mat& depth,
                                                         const PinholeCamera& camera,
                                                         Time stamp) const {
  if (depth.empty() || depth.channels() != 1 ||
      (depth.depth() != CV_16U && depth.depth() != CV_32F)) {
    return fail(DepthToScanError::kInvalidImage,
                "depth_to_scan: the depth image must be a non-empty 16UC1 (mm) or 32FC1 (m) image");
  }
  if (depth.cols != camera.width || depth.rows != camera.height || depth.cols < 2 ||
      !(camera.fx > 0.0) || !(camera.fy > 0.0)) {
    return fail(DepthToScanError::kInvalidImage,
                "depth_to_scan: image {}x{} does not match the camera {}x{} (fx {}, fy {})",
                depth.cols, depth.rows, camera.width, camera.height, camera.fx, camera.fy);
  }
  const int half = options_.scan_height / 2;
  if (half > camera.cy || half > depth.rows - camera.cy) {
    return fail(DepthToScanError::kScanHeight,
                "depth_to_scan: scan_height {} is too large for the image height {} (cy {})",
                options_.scan_height, depth.rows, camera.cy);
  }
  const Eigen::Vector3d left = camera.unproject(0.0, camera.cy, 1.0);
  const Eigen::Vector3d right = camera.unproject(camera.width - 1.0, camera.cy, 1.0);
  const Eigen::Vector3d center = camera.unproject(camera.cx, camera.cy, 1.0);

  DepthScan out;
  out.frame_id = options_.output_frame;
  out.scan_time = options_.scan_time;
  PlanarScan& scan = out.scan;
  scan.stamp = stamp;
  const double angle_max = angle_between(left, center);
  scan.angle_min = -angle_between(center, right);
  scan.angle_increment = (angle_max - scan.angle_min) / (depth.cols - 1);
  scan.time_increment = 0.0;
  scan.range_min = options_.range_min;
  scan.range_max = options_.range_max;
  scan.ranges.assign(static_cast<std::size_t>(depth.cols), std::numeric_limits<float>::quiet_NaN());
  if (depth.depth() == CV_16U) {
    fill<std::uint16_t>(depth, camera, options_.scan_height, scan);
  } else {
    fill<float>(depth, camera, options_.scan_height, scan);
  }
  return out;
}

}  // namespace vantage::slam
