#pragma once
// A planar laser scan from the rows around the principal point of a registered depth image,
// with the behaviour of ROS depthimage_to_laserscan: for robots whose only range sensor is an
// RGB-D camera.
//
// Output frame: `output_frame` names a frame at the camera's optical centre with x along the
// optical axis, y to the left and z up (x = optical z, y = -optical x, z = -optical y). Beam i
// points at angle_min + i * angle_increment in that frame: angle_max is the angle of the ray of
// the left image edge (u = 0, v = cy), angle_min minus the angle of the right edge (u = width -
// 1), and the width beams are spaced evenly between them. Each pixel (u, v) of the scan_height
// rows centred on cy lands in beam floor((theta(u) - angle_min) / angle_increment) with
// theta(u) = -atan((u - cx) / fx), at range sqrt(x^2 + z^2) (the range in the horizontal plane;
// the vertical offset is ignored); a beam keeps its shortest range within [range_min,
// range_max]. Beams that saw nothing valid are NaN; invalid depths (0 in CV_16UC1, non-finite in
// CV_32FC1) never count.

#include <string>

#include <opencv2/core/mat.hpp>

#include <vantage/base/camera_model.hpp>
#include <vantage/base/options_fwd.hpp>
#include <vantage/base/planar_scan.hpp>
#include <vantage/base/result.hpp>
#include <vantage/base/time.hpp>

namespace vantage::slam {

enum class DepthToScanError {
  kInvalidOptions,  ///< an option out of range
  kInvalidImage,    ///< wrong encoding, empty image, or an image that does not fit the camera
  kScanHeight,      ///< scan_height does not fit around the principal point
};

struct DepthToScanOptions {
  double scan_time = 0.033;  ///< seconds between scans (LaserScan.scan_time)
  double range_min = 0.45;   ///< metres
  double range_max = 10.0;   ///< metres
  int scan_height = 1;       ///< image rows used, centred on cy
  std::string output_frame = "camera_depth_frame";

  /// Ranges (schema()), then range_min < range_max and a frame name.
  Result<void, DepthToScanError> validate() const;
  /// Each option with its range, unit and description.
  static const options::Schema<DepthToScanOptions>& schema();
};

struct DepthScan {
  PlanarScan scan;
  std::string frame_id;  ///< options.output_frame
  double scan_time = 0.0;
};

class DepthToScan {
 public:
  static Result<DepthToScan, DepthToScanError> create(const DepthToScanOptions& options);

  /// `depth` is CV_16UC1 (millimetres) or CV_32FC1 (metres), registered to `camera`.
  Result<DepthScan, DepthToScanError> convert(const cv::Mat& depth, const PinholeCamera& camera,
                                              Time stamp) const;

  const DepthToScanOptions& options() const { return options_; }

 private:
  explicit DepthToScan(DepthToScanOptions options) : options_(std::move(options)) {}
  DepthToScanOptions options_;
};

}  // namespace vantage::slam
