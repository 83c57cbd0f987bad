#pragma once
// ASUS Xtion Pro Live model: 640x480 RGB (rgb8: CV_8UC3 in R, G, B order) and depth registered
// to it (16UC1: CV_16UC1 millimetres along the optical axis, 0 = no return), 30 Hz, 58 x 45
// degree field of view, frame `camera_rgb_optical_frame` (z forward, x right, y down).
// Depth is valid from depth_min to depth_max and is modelled like a structured-light sensor: the
// disparity f * baseline / z (pixels) gets Gaussian noise of depth_noise_coefficient * f *
// baseline pixels, which makes the depth error grow as depth_noise_coefficient * z^2, and is
// rounded to 1 / disparity_subpixels pixel before conversion to millimetres. RGB gets Gaussian
// intensity noise. Image noise comes from a fixed table of normal samples read at offsets drawn
// per frame and column from the noise key.
//
// Rendering is 2.5D: one grid ray per image column (vantage::grid::GridLine), walls extruded to
// the world's wall height, floor and ceiling planes, objects as boxes and cylinders with their
// colour and, on recognisable sides, their texture. The camera must be level (no pitch or roll).

#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vantage/base/camera_model.hpp>
#include <vantage/base/depth_camera.hpp>
#include <vantage/base/options_fwd.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/sim/error.hpp>
#include <vantage/sim/mount.hpp>
#include <vantage/sim/world.hpp>

namespace vantage::sim {

struct CameraOptions {
  double rate = 30.0;                              ///< Hz
  int width = 640;                                 ///< pixels
  int height = 480;                                ///< pixels
  double hfov = DepthCameraSpec{}.hfov;            ///< radians
  double vfov = 45.0 * std::numbers::pi / 180.0;   ///< radians
  double depth_min = DepthCameraSpec{}.depth_min;  ///< metres
  double depth_max = DepthCameraSpec{}.depth_max;  ///< metres, at most 5
  double depth_noise_coefficient = 1.5e-3;         ///< sigma = this * z^2 (1/m); 0 = none
  double baseline = 0.075;                         ///< projector-camera baseline, metres
  int disparity_subpixels = 8;                     ///< 0 = no disparity quantisation
  double rgb_noise_stddev = 2.0;                   ///< intensity levels (0-255)
  double ambient = 0.45;                           ///< share of light independent of incidence
  double attenuation = 0.04;                       ///< brightness 1 / (1 + this * depth)
  SensorMount mount{0.10, 0.0, 0.45, 0.0};
  std::string frame_id = "camera_rgb_optical_frame";

  /// Every option but mount (a SensorMount, no parameter type).
  static const options::Schema<CameraOptions>& schema();
  SimResult<void> validate() const;
};

/// Ground truth of one object in one camera frame (objects with a class and >= 1 visible pixel).
struct ObjectView {
  int object = -1;  ///< index into World::objects()
  std::string name;
  std::string object_class;
  cv::Rect bbox;                  ///< visible pixels, image coordinates
  cv::Rect full_bbox;             ///< the object's projection without occluders
  int pixel_area = 0;             ///< visible pixels
  double visible_fraction = 0.0;  ///< visible pixels / pixels of the unoccluded projection
  double distance = 0.0;          ///< metres, optical centre to the object's centre
  /// Radians between the ray from the recognisable side's centre to the camera and that side's
  /// outward normal (0 = seen head-on), the smallest over the object's recognisable sides;
  /// nothing when the object has none.
  std::optional<double> viewing_angle;
  std::uint8_t best_side = 0;  ///< the side:: bit giving viewing_angle
};

struct RgbdImage {
  cv::Mat rgb;                      ///< CV_8UC3, R G B order
  cv::Mat depth;                    ///< CV_16UC1, millimetres, 0 = no return
  std::vector<ObjectView> objects;  ///< ground truth
};

struct Textures;

class Camera {
 public:
  static SimResult<Camera> create(CameraOptions options);
  Camera(Camera&&) noexcept;
  Camera& operator=(Camera&&) noexcept;
  ~Camera();

  const CameraOptions& options() const { return options_; }
  /// Intrinsics of the RGB image (and of the registered depth image).
  const PinholeCamera& intrinsics() const { return intrinsics_; }
  /// world <- camera_rgb_optical_frame for the robot at base_pose.
  Eigen::Isometry3d optical_pose(const Pose2& base_pose) const;

  /// Renders the view from the robot at base_pose (world frame) into `out`, reusing its
  /// buffers. `noise_key` selects the noise pattern (same key, same image).
  void render(const World& world, const Pose2& base_pose, std::uint64_t noise_key,
              RgbdImage& out) const;
  /// The ground truth render() gives in out.objects (the same objects, boxes, areas and
  /// fractions), without shading the images: out.rgb and out.depth are left as they are.
  void view_objects(const World& world, const Pose2& base_pose, RgbdImage& out) const;

 private:
  Camera(CameraOptions options, std::shared_ptr<const Textures> textures);
  void render_impl(const World& world, const Pose2& base_pose, std::uint64_t noise_key,
                   RgbdImage& out, bool images) const;
  CameraOptions options_;
  PinholeCamera intrinsics_;
  std::shared_ptr<const Textures> textures_;  ///< immutable, shared by every camera
};

}  // namespace vantage::sim
