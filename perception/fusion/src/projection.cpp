#include <algorithm>
#include <cmath>
#include <limits>

#include <vantage/base/options.hpp>
#include <vantage/perception/projection.hpp>

namespace vantage::perception {
namespace {

struct DepthSample {
  int u = 0;
  int v = 0;
  double depth = 0.0;
};

FusionResult<void> check_depth(const cv::Mat& depth_mm) {
  if (depth_mm.empty() || depth_mm.type() != CV_16UC1) {
    return fail(FusionError::kInvalidInput,
                "fusion: depth must be a non-empty CV_16UC1 image in millimetres, got {}x{} of "
                "type {}",
                depth_mm.cols, depth_mm.rows, depth_mm.type());
  }
  return {};
}

FusionResult<void> check_camera(const cv::Mat& depth_mm, const PinholeCamera& camera) {
  if (depth_mm.cols != camera.width || depth_mm.rows != camera.height) {
    return fail(FusionError::kInvalidInput,
                "fusion: depth image is {}x{} but the camera is {}x{} (must be registered)",
                depth_mm.cols, depth_mm.rows, camera.width, camera.height);
  }
  return {};
}

void push_point(std::vector<Eigen::Vector3d>& out, const PixelToPoint& unproject,
                const Eigen::Isometry3d& pose, int u, int v, double depth, double min_height) {
  if (auto p = unproject(u, v, depth)) {
    const Eigen::Vector3d q = pose * *p;
    if (q.z() >= min_height) out.push_back(q);
  }
}

}  // namespace

const options::Schema<ProjectionOptions>& ProjectionOptions::schema() {
  using O = ProjectionOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    o.add("min_depth", &O::min_depth, {0.0, 100.0}, "m", "Nearer depth values are ignored")
        .add("max_depth", &O::max_depth, {0.0, 100.0}, "m", "Farther depth values are ignored")
        .add("pixel_stride", &O::pixel_stride, {1, 64}, "",
             "Every n-th pixel of a detection is projected")
        .add("box_depth_band", &O::box_depth_band, {0.001, 10.0}, "m",
             "Band around a box's median depth that belongs to it")
        .add("min_height", &O::min_height, {-10.0, 10.0}, "m",
             "Height above the floor; lower proposal points are dropped")
        .add("observe_stride", &O::observe_stride, {1, 64}, "",
             "Pixel stride of the depth points that mark space as seen");
    return o;
  }();
  return s;
}

FusionResult<void> ProjectionOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(FusionError::kInvalidOptions, "projection.{}", *e);
  }
  if (!(min_depth < max_depth)) {
    return fail(FusionError::kInvalidOptions, "fusion: need 0 <= min_depth ({}) < max_depth ({})",
                min_depth, max_depth);
  }
  return {};
}

PixelToPoint pinhole_unprojector(const PinholeCamera& camera) {
  return [camera](int u, int v, double depth) -> std::optional<Eigen::Vector3d> {
    return camera.unproject(u, v, depth);
  };
}

FusionResult<std::vector<Eigen::Vector3d>> detection_points(
    const Detection& detection, const cv::Mat& depth_mm, const PixelToPoint& unproject,
    const Eigen::Isometry3d& map_from_sensor, const ProjectionOptions& o) {
  if (auto ok = check_depth(depth_mm); !ok) return std::unexpected(ok.error());
  const cv::Rect image(0, 0, depth_mm.cols, depth_mm.rows);
  const int stride = o.pixel_stride;
  std::vector<Eigen::Vector3d> out;

  if (detection.has_mask()) {
    const cv::Rect roi = detection.mask_roi & image;
    for (int v = roi.y; v < roi.br().y; v += stride) {
      const std::uint16_t* d = depth_mm.ptr<std::uint16_t>(v);
      const std::uint8_t* m = detection.mask.ptr<std::uint8_t>(v - detection.mask_roi.y);
      for (int u = roi.x; u < roi.br().x; u += stride) {
        if (m[u - detection.mask_roi.x] == 0 || d[u] == 0) continue;
        const double depth = d[u] * 1e-3;
        if (depth < o.min_depth || depth > o.max_depth) continue;
        push_point(out, unproject, map_from_sensor, u, v, depth, o.min_height);
      }
    }
    return out;
  }

  const cv::Rect roi = detection.box.pixel_rect(depth_mm.size());
  std::vector<DepthSample> samples;
  for (int v = roi.y; v < roi.br().y; v += stride) {
    const std::uint16_t* d = depth_mm.ptr<std::uint16_t>(v);
    for (int u = roi.x; u < roi.br().x; u += stride) {
      if (d[u] == 0) continue;
      const double depth = d[u] * 1e-3;
      if (depth >= o.min_depth && depth <= o.max_depth) samples.push_back({u, v, depth});
    }
  }
  if (samples.empty()) return out;
  std::vector<double> depths(samples.size());
  std::transform(samples.begin(), samples.end(), depths.begin(),
                 [](const DepthSample& s) { return s.depth; });
  const auto mid = depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2);
  std::nth_element(depths.begin(), mid, depths.end());
  const double median = *mid;
  out.reserve(samples.size());
  for (const DepthSample& s : samples) {
    if (std::abs(s.depth - median) <= o.box_depth_band) {
      push_point(out, unproject, map_from_sensor, s.u, s.v, s.depth, o.min_height);
    }
  }
  return out;
}

FusionResult<std::vector<Eigen::Vector3d>> detection_points(
    const Detection& detection, const cv::Mat& depth_mm, const PinholeCamera& camera,
    const Eigen::Isometry3d& map_from_camera, const ProjectionOptions& o) {
  if (auto ok = check_depth(depth_mm); !ok) return std::unexpected(ok.error());
  if (auto ok = check_camera(depth_mm, camera); !ok) return std::unexpected(ok.error());
  return detection_points(detection, depth_mm, pinhole_unprojector(camera), map_from_camera, o);
}

FusionResult<std::vector<Eigen::Vector3d>> depth_points(const cv::Mat& depth_mm,
                                                        const PixelToPoint& unproject,
                                                        const Eigen::Isometry3d& map_from_sensor,
                                                        const ProjectionOptions& o) {
  if (auto ok = check_depth(depth_mm); !ok) return std::unexpected(ok.error());
  std::vector<Eigen::Vector3d> out;
  const int stride = o.observe_stride;
  for (int v = 0; v < depth_mm.rows; v += stride) {
    const std::uint16_t* d = depth_mm.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth_mm.cols; u += stride) {
      if (d[u] == 0) continue;
      const double depth = d[u] * 1e-3;
      if (depth < o.min_depth || depth > o.max_depth) continue;
      push_point(out, unproject, map_from_sensor, u, v, depth,
                 -std::numeric_limits<double>::infinity());
    }
  }
  return out;
}

FusionResult<std::vector<IntegrationResult>> integrate_view(
    LabelMap& map, std::int64_t view_id, std::span<const Detection> detections,
    const cv::Mat& depth_mm, const PixelToPoint& unproject,
    const Eigen::Isometry3d& map_from_sensor, const ProjectionOptions& o) {
  if (auto ok = o.validate(); !ok) return std::unexpected(ok.error());
  auto seen = depth_points(depth_mm, unproject, map_from_sensor, o);
  if (!seen) return std::unexpected(seen.error());
  map.observe(*seen);
  std::vector<IntegrationResult> results;
  results.reserve(detections.size());
  for (const Detection& d : detections) {
    auto points = detection_points(d, depth_mm, unproject, map_from_sensor, o);
    if (!points) return std::unexpected(points.error());
    Proposal proposal{view_id, d.class_name, d.score, std::move(*points)};
    results.push_back(map.integrate(proposal));
  }
  return results;
}

FusionResult<std::vector<IntegrationResult>> integrate_view(
    LabelMap& map, std::int64_t view_id, std::span<const Detection> detections,
    const cv::Mat& depth_mm, const PinholeCamera& camera, const Eigen::Isometry3d& map_from_camera,
    const ProjectionOptions& o) {
  if (auto ok = check_depth(depth_mm); !ok) return std::unexpected(ok.error());
  if (auto ok = check_camera(depth_mm, camera); !ok) return std::unexpected(ok.error());
  return integrate_view(map, view_id, detections, depth_mm, pinhole_unprojector(camera),
                        map_from_camera, o);
}

}  // namespace vantage::perception
