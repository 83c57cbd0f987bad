#pragma once
// From 2D detections and a registered depth image to 3D points in the map frame.
//
// Depth images are CV_16UC1 in millimetres, 0 = no return, registered to the colour image the
// detections were made on (same size). With a mask, every mask pixel with a valid depth gives a
// point. With a box only, the box also covers background; its points are those whose depth lies
// within `box_depth_band` of the median depth in the box (the object is taken to be the dominant
// surface of its box). Points lower than `min_height` above the floor (z = 0 in the map frame)
// are dropped from proposals: they are the floor around an object's base, not the object.

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vantage/base/camera_model.hpp>
#include <vantage/base/options_fwd.hpp>
#include <vantage/perception/detection.hpp>
#include <vantage/perception/label_map.hpp>

namespace vantage::perception {

struct ProjectionOptions {
  double min_depth = 0.4;       ///< metres; nearer depth values are ignored
  double max_depth = 5.0;       ///< metres; farther depth values are ignored
  int pixel_stride = 1;         ///< use every n-th pixel in x and y
  double box_depth_band = 0.3;  ///< metres around the box's median depth (box-only detections)
  double min_height = 0.03;     ///< metres above the floor; lower proposal points are dropped
  int observe_stride = 4;       ///< pixel stride of the depth points that mark space as seen

  /// The ranges of schema(), then min_depth < max_depth.
  FusionResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options (parameters "projection.*").
  static const options::Schema<ProjectionOptions>& schema();
};

/// The point (sensor frame, metres) seen at integer pixel (u, v) with depth value `depth`
/// (metres, as the image stores it), or nothing. For a pinhole camera that is
/// PinholeCamera::unproject(u, v, depth); a panorama supplies its own projection.
using PixelToPoint = std::function<std::optional<Eigen::Vector3d>(int u, int v, double depth)>;

/// Points of one detection in the map frame (`map_from_sensor` = pose of the sensor frame in
/// `map`). Fails with kInvalidInput when the depth image is not CV_16UC1.
FusionResult<std::vector<Eigen::Vector3d>> detection_points(
    const Detection& detection, const cv::Mat& depth_mm, const PixelToPoint& unproject,
    const Eigen::Isometry3d& map_from_sensor, const ProjectionOptions& options);

/// The same for a pinhole camera (optical frame); the depth image must be camera-sized.
FusionResult<std::vector<Eigen::Vector3d>> detection_points(
    const Detection& detection, const cv::Mat& depth_mm, const PinholeCamera& camera,
    const Eigen::Isometry3d& map_from_camera, const ProjectionOptions& options);

/// Every `observe_stride`-th valid depth pixel in the map frame.
FusionResult<std::vector<Eigen::Vector3d>> depth_points(const cv::Mat& depth_mm,
                                                        const PixelToPoint& unproject,
                                                        const Eigen::Isometry3d& map_from_sensor,
                                                        const ProjectionOptions& options);

/// One view: marks what the depth image saw, then fuses each detection (in the given order)
/// as a proposal of `view_id`. Returns one result per detection.
FusionResult<std::vector<IntegrationResult>> integrate_view(
    LabelMap& map, std::int64_t view_id, std::span<const Detection> detections,
    const cv::Mat& depth_mm, const PixelToPoint& unproject,
    const Eigen::Isometry3d& map_from_sensor, const ProjectionOptions& options);

/// integrate_view for a pinhole camera.
FusionResult<std::vector<IntegrationResult>> integrate_view(
    LabelMap& map, std::int64_t view_id, std::span<const Detection> detections,
    const cv::Mat& depth_mm, const PinholeCamera& camera, const Eigen::Isometry3d& map_from_camera,
    const ProjectionOptions& options);

/// The pinhole camera as a PixelToPoint.
PixelToPoint pinhole_unprojector(const PinholeCamera& camera);

}  // namespace vantage::perception
