#pragma once
// A detector that runs a network the user supplies with OpenCV dnn (OpenCV back-end, CPU). No
// model is downloaded: the files are given by path.
//
// Supported models, by file: a TensorFlow frozen graph (.pb with its .pbtxt, e.g. the seed's
// faster_rcnn_resnet50_coco from the TF Object Detection API), ONNX (.onnx, e.g. a YOLOv5/YOLOv8
// export), Darknet (.cfg + .weights) and Caffe (.prototxt + .caffemodel); OpenCV picks the importer
// from the extensions. The output layout is chosen with `output_format`:
//   kDetectionOutput  rows of 7 [image, class, score, x1, y1, x2, y2], coordinates normalised to
//                     [0, 1] (TF Object Detection API graphs, Caffe SSD "DetectionOutput")
//   kYolo             rows of [cx, cy, w, h, objectness, class scores...] in network input
//                     pixels (YOLOv5 ONNX export), score = objectness * class score
//   kYoloNormalized   the same rows with coordinates normalised to [0, 1] (Darknet region/yolo)
//   kYoloV8           one output [4 + classes, N]: columns [cx, cy, w, h, class scores...] in
//                     network input pixels, no objectness (YOLOv8 ONNX export)
// The image is resized to the input size without letterboxing; boxes are scaled back to the
// frame. Detections below confidence_threshold are dropped, the rest go through per-class NMS.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <vantage/base/options_fwd.hpp>
#include <vantage/perception/detection.hpp>

namespace vantage::perception {

enum class DnnOutputFormat { kDetectionOutput, kYolo, kYoloNormalized, kYoloV8 };

struct DnnOptions {
  std::filesystem::path model;        ///< .pb / .onnx / .weights / .caffemodel
  std::filesystem::path config;       ///< .pbtxt / .cfg / .prototxt; empty for ONNX
  std::filesystem::path class_names;  ///< text file, one class name per line
  DnnOutputFormat output_format = DnnOutputFormat::kDetectionOutput;
  // Defaults: the TF Object Detection API Faster R-CNN as OpenCV's samples run it.
  int input_width = 800;     ///< pixels
  int input_height = 600;    ///< pixels
  double pixel_scale = 1.0;  ///< multiplies pixel values after mean subtraction (1/255 for YOLO)
  cv::Scalar mean = {0.0, 0.0, 0.0};  ///< subtracted per channel, in the network's channel order
  bool network_bgr = false;           ///< the network expects BGR (Caffe); frames are RGB
  double confidence_threshold = 0.5;
  double nms_threshold = 0.4;  ///< box IoU above which the lower-scored box is suppressed
  /// Subtracted from the network's class index before looking up class_names (e.g. 1 for a
  /// 1-based label map whose background class is not in the file).
  int class_id_offset = 0;

  /// The ranges of the options (schema()), then a model and a class names file are given.
  DetectorResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options (parameters "dnn.*"), all but `mean`
  /// (a cv::Scalar: whoever binds the options carries it as a list of 3 or 4 numbers).
  static const options::Schema<DnnOptions>& schema();
};

/// Class names, one per line (trailing whitespace and '\r' stripped; empty lines kept so that
/// line numbers stay indices). Errors: kClassNamesNotFound, kClassNamesInvalid (no name at all).
DetectorResult<std::vector<std::string>> load_class_names(const std::filesystem::path& path);

/// A raw detection of a network in frame pixels, before thresholds and NMS.
struct RawDetection {
  PixelBox box;
  int class_id = -1;
  double score = 0.0;
};

/// Decodes the network outputs (float blobs as OpenCV returns them) into raw detections in
/// pixels of a `frame`-sized image, for a network with the given input size. Rows scoring below
/// `min_score` are skipped. Fails with kModelInvalid when an output has an unexpected shape.
DetectorResult<std::vector<RawDetection>> decode_outputs(const std::vector<cv::Mat>& outputs,
                                                         DnnOutputFormat format, cv::Size input,
                                                         cv::Size frame, double min_score);

/// Confidence threshold, per-class NMS and class names; best score first.
std::vector<Detection> finish_detections(const std::vector<RawDetection>& raw,
                                         const std::vector<std::string>& class_names,
                                         const DnnOptions& options);

class DnnDetector final : public Detector {
 public:
  /// Loads the class names and the network. Errors: kModelNotFound, kConfigNotFound,
  /// kClassNamesNotFound, kClassNamesInvalid, kModelInvalid (OpenCV cannot import it),
  /// kInvalidOptions.
  static DetectorResult<DnnDetector> create(const DnnOptions& options);

  DnnDetector(DnnDetector&&) noexcept;
  DnnDetector& operator=(DnnDetector&&) noexcept;
  ~DnnDetector() override;

  std::string_view backend() const override { return "dnn"; }
  DetectorResult<std::vector<Detection>> detect(const DetectorFrame& frame) override;

  const std::vector<std::string>& class_names() const { return class_names_; }
  const DnnOptions& options() const { return options_; }

 private:
  struct Network;
  DnnDetector(DnnOptions options, std::vector<std::string> names, std::unique_ptr<Network> net);

  DnnOptions options_;
  std::vector<std::string> class_names_;
  std::unique_ptr<Network> net_;
};

}  // namespace vantage::perception
