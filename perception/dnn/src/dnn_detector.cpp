#include <system_error>

#include <opencv2/dnn.hpp>

#include <vantage/base/options.hpp>
#include <vantage/perception/dnn_detector.hpp>

namespace vantage::perception {

struct DnnDetector::Network {
  cv::dnn::Net net;
  std::vector<std::string> outputs;
};

const options::Schema<DnnOptions>& DnnOptions::schema() {
  using O = DnnOptions;
  // Paths as text: a generic accessor reaches the std::filesystem::path members.
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    o.add_text(
         "model", [](auto& d) -> auto& { return d.model; },
         "Model file (.pb, .onnx, .weights, .caffemodel)")
        .add_text(
            "config", [](auto& d) -> auto& { return d.config; },
            "Model config (.pbtxt, .cfg, .prototxt); empty for ONNX")
        .add_text(
            "class_names", [](auto& d) -> auto& { return d.class_names; },
            "Text file with one class name per line")
        .add("output_format", &O::output_format,
             {{"detection_output", DnnOutputFormat::kDetectionOutput},
              {"yolo", DnnOutputFormat::kYolo},
              {"yolo_normalized", DnnOutputFormat::kYoloNormalized},
              {"yolo_v8", DnnOutputFormat::kYoloV8}},
             "Output layout: detection_output | yolo | yolo_normalized | yolo_v8")
        .add("input_width", &O::input_width, {1, 8192}, "px", "Network input width")
        .add("input_height", &O::input_height, {1, 8192}, "px", "Network input height")
        .add("pixel_scale", &O::pixel_scale, {1e-9, 1e9}, "",
             "Multiplies pixel values after mean subtraction")
        .add("network_bgr", &O::network_bgr, "The network expects BGR input")
        .add("confidence_threshold", &O::confidence_threshold, {0.0, 1.0}, "",
             "Detections scoring lower are dropped")
        .add("nms_threshold", &O::nms_threshold, {0.0, 1.0}, "",
             "Box IoU above which the lower-scored box is suppressed")
        .add("class_id_offset", &O::class_id_offset, {-1000, 1000}, "",
             "Subtracted from the network's class index");
    return o;
  }();
  return s;
}

DetectorResult<void> DnnOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(DetectorError::kInvalidOptions, "dnn.{}", *e);
  }
  if (model.empty()) return fail(DetectorError::kInvalidOptions, "dnn: no model file given");
  if (class_names.empty()) {
    return fail(DetectorError::kInvalidOptions, "dnn: no class names file given");
  }
  return {};
}

DnnDetector::DnnDetector(DnnOptions options, std::vector<std::string> names,
                         std::unique_ptr<Network> net)
    : options_(std::move(options)), class_names_(std::move(names)), net_(std::move(net)) {}
DnnDetector::DnnDetector(DnnDetector&&) noexcept = default;
DnnDetector& DnnDetector::operator=(DnnDetector&&) noexcept = default;
DnnDetector::~DnnDetector() = default;

DetectorResult<DnnDetector> DnnDetector::create(const DnnOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(options.model, ec)) {
    return fail(DetectorError::kModelNotFound, "{}: model file not found", options.model.string());
  }
  if (!options.config.empty() && !std::filesystem::is_regular_file(options.config, ec)) {
    return fail(DetectorError::kConfigNotFound, "{}: model config file not found",
                options.config.string());
  }
  auto names = load_class_names(options.class_names);
  if (!names) return std::unexpected(names.error());

  auto network = std::make_unique<Network>();
  try {
    network->net = cv::dnn::readNet(options.model.string(), options.config.string());
  } catch (const cv::Exception& e) {
    return fail(DetectorError::kModelInvalid, "{}: OpenCV dnn cannot load the model: {}",
                options.model.string(), e.what());
  }
  if (network->net.empty()) {
    return fail(DetectorError::kModelInvalid, "{}: OpenCV dnn loaded an empty network",
                options.model.string());
  }
  network->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  network->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  network->outputs = network->net.getUnconnectedOutLayersNames();
  if (network->outputs.empty()) {
    return fail(DetectorError::kModelInvalid, "{}: the network has no output",
                options.model.string());
  }
  return DnnDetector(options, std::move(*names), std::move(network));
}

DetectorResult<std::vector<Detection>> DnnDetector::detect(const DetectorFrame& frame) {
  const cv::Mat& rgb = frame.rgb;
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    return fail(DetectorError::kInvalidInput,
                "dnn: needs an rgb8 image (CV_8UC3), got {}x{} of type {}", rgb.cols, rgb.rows,
                rgb.type());
  }
  const cv::Size input(options_.input_width, options_.input_height);
  std::vector<cv::Mat> outputs;
  try {
    // blobFromImage computes (pixel - mean) * scale, swapping R and B when asked.
    const cv::Mat blob = cv::dnn::blobFromImage(rgb, options_.pixel_scale, input, options_.mean,
                                                options_.network_bgr, false, CV_32F);
    net_->net.setInput(blob);
    net_->net.forward(outputs, net_->outputs);
  } catch (const cv::Exception& e) {
    return fail(DetectorError::kInference, "{}: inference failed: {}", options_.model.string(),
                e.what());
  }
  auto raw = decode_outputs(outputs, options_.output_format, input, rgb.size(),
                            options_.confidence_threshold);
  if (!raw) return std::unexpected(raw.error());
  return finish_detections(*raw, class_names_, options_);
}

}  // namespace vantage::perception
