#pragma once
// 2D detections and the detector interface shared by every back-end (saliency, dnn, sim).
//
// Image coordinates are pixels with x right and y down. A box uses the OpenCV convention: pixel
// (u, v) covers [u, u + 1) x [v, v + 1), so a box that covers exactly pixel columns a..b has
// x_min = a and width = b - a + 1. (PinholeCamera puts pixel centres at integers: the centre of
// pixel u is at box coordinate u + 0.5.)
//
// A Detection maps onto vision_msgs/Detection2D: bbox.center = box.center(), bbox.size_x/size_y
// = width/height, one ObjectHypothesisWithPose {class_id = class_name, score}.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include <vantage/base/result.hpp>

namespace vantage::perception {

struct PixelBox {
  double x_min = 0.0;   ///< pixels, left edge
  double y_min = 0.0;   ///< pixels, top edge
  double width = 0.0;   ///< pixels
  double height = 0.0;  ///< pixels

  double x_max() const { return x_min + width; }
  double y_max() const { return y_min + height; }
  double area() const { return width * height; }
  cv::Point2d center() const { return {x_min + 0.5 * width, y_min + 0.5 * height}; }
  /// The integer pixel rectangle of the pixels the box touches, clipped to `image`.
  cv::Rect pixel_rect(cv::Size image) const;
  static PixelBox from_rect(const cv::Rect& r) {
    return {static_cast<double>(r.x), static_cast<double>(r.y), static_cast<double>(r.width),
            static_cast<double>(r.height)};
  }
};

/// Intersection over union of two boxes (0 when either is empty).
double box_iou(const PixelBox& a, const PixelBox& b);

struct Detection {
  PixelBox box;
  std::string class_name;  ///< COCO name, or the saliency detector's generic class ("object")
  int class_id = -1;       ///< index into the detector's class list; -1 when it has none
  double score = 0.0;      ///< confidence in [0, 1]
  /// Optional segment: `mask` (CV_8UC1, non-zero = object) covers `mask_roi` of the image
  /// (mask.size() == mask_roi.size()). Empty for box-only detectors.
  cv::Rect mask_roi;
  cv::Mat mask;
  /// The ground-truth object this detection came from (sim detector); -1 for a false positive
  /// or a detector without ground truth.
  int truth_id = -1;

  bool has_mask() const { return !mask.empty(); }
};

/// What the simulator knows about one object in a camera frame (input of the sim detector).
struct ObjectInView {
  int id = -1;                    ///< ground-truth object id
  std::string class_name;         ///< COCO class
  PixelBox box;                   ///< 2D bounding box of the visible part, pixels
  double visible_fraction = 1.0;  ///< unoccluded fraction of the object, [0, 1]
  double distance = 0.0;          ///< camera to object, metres
  /// Angle between the direction from the object to the camera and the outward normal of the
  /// object's recognisable side, radians: 0 = looking straight at that side, pi/2 = grazing,
  /// pi = from behind. NaN when the object has no preferred side.
  double view_angle = 0.0;
  double pixel_area = 0.0;  ///< visible pixels of the object
};

/// One camera frame or panorama given to a detector.
struct DetectorFrame {
  cv::Mat rgb;  ///< CV_8UC3, RGB order (rgb8); may be empty for the sim detector
  /// Image size in pixels; taken from `rgb` when it is set (see size_of()).
  cv::Size size;
  /// Ground truth of the objects in view (sim detector only); the caller owns it for the call.
  std::span<const ObjectInView> ground_truth;

  cv::Size size_of() const { return rgb.empty() ? size : rgb.size(); }
};

enum class DetectorError {
  kInvalidOptions,      ///< an option is out of range or inconsistent
  kInvalidInput,        ///< the frame is empty or has the wrong type
  kModelNotFound,       ///< the model file does not exist
  kConfigNotFound,      ///< the model's config file (.pbtxt/.cfg/.prototxt) does not exist
  kClassNamesNotFound,  ///< the class names file does not exist
  kClassNamesInvalid,   ///< the class names file is empty or unreadable
  kModelInvalid,        ///< the model cannot be loaded or has an unexpected output
  kInference,           ///< running the model failed
  kUnknownBackend,      ///< no detector of that name
};

std::string_view to_string(DetectorError code);

template <typename T>
using DetectorResult = Result<T, DetectorError>;

class Detector {
 public:
  virtual ~Detector() = default;
  /// The back-end name ("saliency", "dnn", "sim").
  virtual std::string_view backend() const = 0;
  /// Detections in one frame, best first (each back-end documents its ranking).
  virtual DetectorResult<std::vector<Detection>> detect(const DetectorFrame& frame) = 0;
};

}  // namespace vantage::perception
