#pragma once
// Cylindrical RGB-D panoramas stitched from the frames of a camera rotating in place.
//
// The panorama frame is upright: its z axis is the cylinder axis (parallel to map z), its origin
// the panorama centre (usually on the rotation axis at camera height), azimuth 0 along its x
// axis. Pixel (column c, row r) looks along azimuth pi - (c + 0.5) * step (left to right is
// clockwise seen from above, as a camera turning right sees it) and unit-cylinder height
// h = top - (r + 0.5) * step = tan(elevation), step = 2 pi / columns (square pixels on the unit
// cylinder). Depth is the CYLINDER DISTANCE rho (horizontal distance from the axis, millimetres,
// 0 = no data): the pixel's point is rho * (cos azimuth, sin azimuth, h) in the panorama frame.

#include <array>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vantage/base/camera_model.hpp>
#include <vantage/base/options_fwd.hpp>
#include <vantage/base/result.hpp>
#include <vantage/base/time.hpp>

namespace vantage::mapping {

enum class PanoramaError {
  kInvalidOptions,  ///< an option is out of range or inconsistent
  kBadFrame,        ///< a frame has the wrong image type or size, or a non-finite pose
  kNoFrames,        ///< finishing a panorama that received no usable frame
  kWrite,           ///< a panorama file cannot be written
  kRead,            ///< a panorama file is missing or not a readable image
  kMetadata,        ///< the metadata file is malformed or does not match the images
};

struct CylindricalProjection {
  int columns = 0;   ///< pixels over 360 degrees
  int rows = 0;      ///< pixels from top to bottom
  double top = 0.0;  ///< unit-cylinder height (tan of elevation) of the upper edge of row 0

  /// Radians per column, and unit-cylinder height per row.
  double step() const { return 2.0 * std::numbers::pi / columns; }
  /// Azimuth (radians, panorama frame) of a column's centre; fractional columns allowed.
  double azimuth(double column) const { return std::numbers::pi - (column + 0.5) * step(); }
  /// Unit-cylinder height (tan of elevation) of a row's centre.
  double height(double row) const { return top - (row + 0.5) * step(); }
  /// The point at cylinder distance 1 seen by a pixel centre, panorama frame.
  Eigen::Vector3d ray(int column, int row) const;
  bool operator==(const CylindricalProjection&) const = default;

  /// Columns over 360 degrees and the elevation range (radians, -pi/2 < min < max < pi/2)
  /// that the rows must cover.
  static Result<CylindricalProjection, PanoramaError> from_fov(int columns, double elevation_min,
                                                               double elevation_max);
};

struct Panorama {
  Time stamp;      ///< of the first frame stitched
  Time end_stamp;  ///< of the last frame given to the builder (the end of the capture window)
  std::string frame_id = "map";                            ///< the frame of `pose`
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< frame_id <- panorama frame
  CylindricalProjection projection;
  /// CV_8UC3, R G B, rows x columns: every direction a frame saw, with or without depth
  cv::Mat rgb;
  cv::Mat depth;        ///< CV_16UC1, cylinder distance in millimetres, 0 = no data
  int frame_count = 0;  ///< frames stitched into it

  /// Point of a pixel in the panorama frame (metres), or nothing for a pixel without data.
  std::optional<Eigen::Vector3d> point(int column, int row) const;
  /// Bytes of the colour and depth images.
  std::size_t image_bytes() const;
};

/// One RGB-D frame with the pose of its camera.
struct RgbdFrame {
  Time stamp;
  /// frame_id <- camera optical frame (z forward, x right, y down), from TF at `stamp`.
  Eigen::Isometry3d camera_pose = Eigen::Isometry3d::Identity();
  cv::Mat rgb;    ///< CV_8UC3, R G B, registered to depth
  cv::Mat depth;  ///< CV_16UC1, millimetres along the optical axis, 0 = no reading
};

struct PanoramaOptions {
  /// Pixels over 360 degrees. 2880 (0.125 deg) is a little coarser than an Xtion at VGA
  /// (570 px/rad, 0.1 deg), so that every panorama pixel receives samples.
  int columns = 2880;
  double elevation_min = -0.40;  ///< radians; the Xtion's 45 deg vertical FOV with some margin
  double elevation_max = 0.40;
  double min_depth = 0.45;  ///< metres along the optical axis; shorter readings are dropped
  double max_depth = 8.0;   ///< metres along the optical axis; longer readings are dropped
  /// Relative depth band around a pixel's nearest sample: samples inside it are averaged, a
  /// nearer one (a closer surface) restarts the pixel, a farther one is occluded and dropped.
  double fusion_tolerance = 0.03;
  /// Radians of camera yaw between used frames (the seed captures every 5 deg); 0 uses all.
  double min_frame_spacing = 5.0 * std::numbers::pi / 180.0;
  /// Fill pixels without samples whose two horizontal or two vertical neighbours agree.
  bool fill_holes = true;
  std::string frame_id = "map";

  /// Ranges (schema()), then an elevation band and depth range that make sense and a frame.
  Result<void, PanoramaError> validate() const;
  /// Each option with its range, unit and description (frame_id is the caller's: not among
  /// them).
  static const options::Schema<PanoramaOptions>& schema();
};

/// Accepts the frames of one 360 degree turn as they come and stitches them (forward mapping of
/// every depth pixel through its 3D point, so that a camera off the rotation axis is handled
/// exactly) into a cylindrical panorama.
class PanoramaBuilder {
 public:
  /// `centre`: frame_id <- the panorama frame; only its position and yaw are used (the
  /// panorama frame is upright).
  static Result<PanoramaBuilder, PanoramaError> create(const PinholeCamera& camera,
                                                       const Eigen::Isometry3d& centre,
                                                       const PanoramaOptions& options);

  /// Stitches a frame, unless it lies within min_frame_spacing of the last used frame (then
  /// returns false). Frames must match the camera's size and the documented image types.
  Result<bool, PanoramaError> add_frame(const RgbdFrame& frame);
  /// Whether add_frame would stitch a frame with this camera pose (frame_id <- optical frame).
  bool would_use(const Eigen::Isometry3d& camera_pose) const;
  /// What add_frame does with a frame it does not stitch, without its images: its yaw counts in
  /// swept_yaw() and its stamp in the panorama's end. Returns false (not stitched), or true when
  /// would_use(camera_pose): then the frame must be given to add_frame instead.
  bool skip_frame(Time stamp, const Eigen::Isometry3d& camera_pose);

  /// The panorama of the frames so far (kNoFrames before the first used frame).
  Result<Panorama, PanoramaError> finish() const;

  std::size_t frames_used() const { return frames_used_; }
  /// Radians of camera yaw swept since the first frame (sum of absolute changes between
  /// consecutive frames, used or not): 2 pi plus the camera's FOV covers the whole circle.
  double swept_yaw() const { return swept_yaw_; }
  const CylindricalProjection& projection() const { return projection_; }

 private:
  // One panorama pixel while stitching.
  struct Sample {
    float nearest = 0.0f;               // metres, cylinder distance of the nearest sample
    float sum = 0.0f;                   // metres, sum of the samples averaged
    std::uint16_t count = 0;            // samples averaged, at most 255
    std::uint16_t r = 0, g = 0, b = 0;  // sums of their colours
  };
  // The colour of a pixel that no depth sample reached (the camera measured no depth there:
  // too far, too near, a dark or shiny surface): frames' pixels without depth, mapped along
  // their ray as if it met a surface at max_depth.
  struct ColourSample {
    std::uint16_t count = 0;  // at most 255
    std::uint16_t r = 0, g = 0, b = 0;
  };
  PanoramaBuilder() = default;
  // Samples are stored in tiles of kTileRows x kTileColumns pixels (8 KiB): a camera row sweeps
  // across several panorama rows, and tiles keep those accesses within a few pages.
  static constexpr int kTileRows = 32;
  static constexpr int kTileColumns = 16;
  std::size_t sample_index(int row, int column) const {
    return ((static_cast<std::size_t>(row / kTileRows) * static_cast<std::size_t>(tiles_across_) +
             static_cast<std::size_t>(column / kTileColumns)) *
                kTileRows +
            static_cast<std::size_t>(row % kTileRows)) *
               kTileColumns +
           static_cast<std::size_t>(column % kTileColumns);
  }

  PinholeCamera camera_;
  PanoramaOptions options_;
  CylindricalProjection projection_;
  Eigen::Isometry3d centre_ = Eigen::Isometry3d::Identity();
  // Camera rays ((u - cx) / fx, (v - cy) / fy, 1) by column and row; per-row scratch.
  std::vector<float> ray_x_, ray_y_;
  std::vector<float> row_rho_;
  std::vector<int> row_index_, row_column_;
  std::vector<std::uint16_t> far_depth_;  // max_depth in millimetres, one per camera column
  std::vector<float> far_rho_;
  std::vector<int> far_index_, far_column_;
  std::vector<Sample> samples_;
  std::vector<ColourSample> colour_only_;   // indexed like samples_
  std::array<float, 256> inverse_count_{};  // 1 / n
  int tiles_across_ = 0;
  std::size_t frames_used_ = 0;
  Time first_stamp_;
  Time last_stamp_;  // of the latest frame given, used or not
  bool have_frame_ = false;
  double last_yaw_ = 0.0;       // of the previous frame
  double last_used_yaw_ = 0.0;  // of the last used frame
  double swept_yaw_ = 0.0;
};

/// A coloured point (metres) in some frame.
struct ColoredPoint {
  Eigen::Vector3f position;
  std::uint8_t r = 0, g = 0, b = 0;
};

/// The points of a panorama's pixels with data, in its frame_id (map), every `stride`-th pixel
/// in both directions.
std::vector<ColoredPoint> panorama_points(const Panorama& panorama, int stride = 1);

}  // namespace vantage::mapping
