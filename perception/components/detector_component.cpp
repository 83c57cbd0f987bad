// vantage::perception::DetectorNode: finds objects in every panorama and publishes them.
//
//   subscribes  panorama                      vantage_msgs/Panorama (reliable)
//               ground_truth/objects_in_view  vantage_msgs/ObjectsInView (sim back-end only,
//                                             reliable, keep last 100)
//   publishes   detections                    vision_msgs/Detection2DArray (reliable): header =
//                                             the panorama's, boxes in panorama pixels, ids
//                                             "<capture_id>-<index>", best score first
//
// Back-ends (parameter `backend`): saliency and dnn look at the panorama's colour image, in
// tiles of tiling.tile_columns columns if set (for a network, about rows x its input aspect);
// sim uses the simulator's ground truth of the camera frames in the panorama's capture window
// (header.stamp .. end_stamp, buffered by stamp): each object's best view gives its detection
// probability, the projection of its world box into the panorama its box. The world boxes must
// be in the panorama's frame (map). A panorama that arrives before the ground truth of its last
// frame waits for it, at most sim.ground_truth_wait seconds (node clock), then is detected on
// what has arrived.
//
// (vantage::perception::Detector is the library's detector interface, hence the Node suffix.)

#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <vantage/component.hpp>
#include <vantage/convert/detection.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/perception/detector_factory.hpp>
#include <vantage/perception/panorama_detection.hpp>

#include "declare.hpp"
#include <vantage_msgs/msg/objects_in_view.hpp>
#include <vantage_msgs/msg/panorama.hpp>
#include <vision_msgs/msg/detection2_d_array.hpp>

namespace vantage::perception {
namespace {

using detail::declare_double;
using detail::declare_int;
using detail::declare_integer;
using detail::declare_plain;

SaliencyOptions declare_saliency(Node& n, std::vector<std::string>& errors) {
  SaliencyOptions o;
  const std::string p = "saliency.";
  o.center_sigma = declare_double(n, p + "center_sigma", o.center_sigma, 0.1, 100.0,
                                  "VOCUS2 centre smoothing, pixels of the pyramid layer");
  o.surround_sigma = declare_double(n, p + "surround_sigma", o.surround_sigma, 0.1, 200.0,
                                    "VOCUS2 surround smoothing, pixels (> center_sigma)");
  o.start_layer = declare_int(n, p + "start_layer", o.start_layer, 0, 10,
                              "First pyramid layer used (0 = input resolution)");
  o.stop_layer = declare_int(n, p + "stop_layer", o.stop_layer, 0, 10, "Last pyramid layer used");
  o.scales_per_layer =
      declare_int(n, p + "scales_per_layer", o.scales_per_layer, 1, 8, "Scales per octave");
  const std::string fusion = declare_plain<std::string>(
      n, p + "fusion", "mean", "Fusion of maps across scales and channels: mean | max");
  if (fusion == "mean") {
    o.fusion = SaliencyFusion::kArithmeticMean;
  } else if (fusion == "max") {
    o.fusion = SaliencyFusion::kMax;
  } else {
    errors.push_back(fmt::format("saliency.fusion must be 'mean' or 'max', got '{}'", fusion));
  }
  o.min_contrast = declare_double(n, p + "min_contrast", o.min_contrast, 0.0, 1.0,
                                  "Raw saliency range below which the image has no salient region");
  o.image_scale = declare_double(n, p + "image_scale", o.image_scale, 0.05, 1.0,
                                 "The image is processed resized by this factor");
  o.growth_thresholds = declare_plain<std::vector<double>>(
      n, p + "growth_thresholds", o.growth_thresholds,
      "Region growing thresholds, fractions of the seed's saliency (seed: 0.6 and 0.7)");
  o.min_mean_saliency = declare_double(n, p + "min_mean_saliency", o.min_mean_saliency, 0.0, 255.0,
                                       "Blobs of lower mean saliency (0..255) are dropped");
  o.max_blob_overlap = declare_double(n, p + "max_blob_overlap", o.max_blob_overlap, 0.0, 1.0,
                                      "Pixel IoU above which the lower-scored blob is dropped");
  o.max_blobs_per_threshold =
      declare_int(n, p + "max_blobs_per_threshold", o.max_blobs_per_threshold, 1, 1000,
                  "Seeds tried per growth threshold");
  o.min_blob_area =
      declare_int(n, p + "min_blob_area", o.min_blob_area, 1, 100000000, "Pixels of a blob");
  o.segmentation_sigma = declare_double(n, p + "segmentation_sigma", o.segmentation_sigma, 0.0,
                                        10.0, "Felzenszwalb-Huttenlocher smoothing");
  o.segmentation_k = declare_double(n, p + "segmentation_k", o.segmentation_k, 0.0, 1e6,
                                    "Felzenszwalb-Huttenlocher scale k");
  o.segmentation_min_size = declare_int(n, p + "segmentation_min_size", o.segmentation_min_size, 1,
                                        100000000, "Pixels of the smallest segment");
  o.segment_min_overlap = declare_double(n, p + "segment_min_overlap", o.segment_min_overlap, 0.0,
                                         1.0, "Fraction of a segment inside a blob to join it");
  o.segment_fallback_overlap =
      declare_double(n, p + "segment_fallback_overlap", o.segment_fallback_overlap, 0.0, 1.0,
                     "Lowest segment overlap tried when none reaches segment_min_overlap");
  o.segment_overlap_step = declare_double(n, p + "segment_overlap_step", o.segment_overlap_step,
                                          0.001, 1.0, "Step of that fallback");
  o.max_candidate_iou = declare_double(n, p + "max_candidate_iou", o.max_candidate_iou, 0.0, 1.0,
                                       "Mask IoU above which a lower-ranked candidate is dropped");
  o.class_name = declare_plain<std::string>(n, p + "class_name", o.class_name,
                                            "Class name of every saliency detection");
  return o;
}

DnnOptions declare_dnn(Node& n, std::vector<std::string>& errors) {
  DnnOptions o;
  const std::string p = "dnn.";
  o.model = declare_plain<std::string>(n, p + "model", "",
                                       "Model file (.pb, .onnx, .weights, .caffemodel)");
  o.config = declare_plain<std::string>(n, p + "config", "",
                                        "Model config (.pbtxt, .cfg, .prototxt); empty for ONNX");
  o.class_names = declare_plain<std::string>(n, p + "class_names", "",
                                             "Text file with one class name per line");
  const std::string format = declare_plain<std::string>(
      n, p + "output_format", "detection_output",
      "Output layout: detection_output | yolo | yolo_normalized | yolo_v8");
  if (format == "detection_output") {
    o.output_format = DnnOutputFormat::kDetectionOutput;
  } else if (format == "yolo") {
    o.output_format = DnnOutputFormat::kYolo;
  } else if (format == "yolo_normalized") {
    o.output_format = DnnOutputFormat::kYoloNormalized;
  } else if (format == "yolo_v8") {
    o.output_format = DnnOutputFormat::kYoloV8;
  } else {
    errors.push_back(fmt::format(
        "dnn.output_format must be detection_output, yolo, yolo_normalized or yolo_v8, got '{}'",
        format));
  }
  o.input_width = declare_int(n, p + "input_width", o.input_width, 1, 8192, "Network input width");
  o.input_height =
      declare_int(n, p + "input_height", o.input_height, 1, 8192, "Network input height");
  o.pixel_scale = declare_double(n, p + "pixel_scale", o.pixel_scale, 1e-9, 1e9,
                                 "Multiplies pixel values after mean subtraction");
  const std::vector<double> mean = declare_plain<std::vector<double>>(
      n, p + "mean", {0.0, 0.0, 0.0}, "Subtracted per channel (3 values, network channel order)");
  if (mean.size() == 3 || mean.size() == 4) {
    o.mean = cv::Scalar(mean[0], mean[1], mean[2], mean.size() == 4 ? mean[3] : 0.0);
  } else {
    errors.push_back(fmt::format("dnn.mean must have 3 values, got {}", mean.size()));
  }
  o.network_bgr =
      declare_plain<bool>(n, p + "network_bgr", o.network_bgr, "The network expects BGR input");
  o.confidence_threshold = declare_double(n, p + "confidence_threshold", o.confidence_threshold,
                                          0.0, 1.0, "Detections scoring lower are dropped");
  o.nms_threshold = declare_double(n, p + "nms_threshold", o.nms_threshold, 0.0, 1.0,
                                   "Box IoU above which the lower-scored box is suppressed");
  o.class_id_offset = declare_int(n, p + "class_id_offset", o.class_id_offset, -1000, 1000,
                                  "Subtracted from the network's class index");
  return o;
}

SimDetectorOptions declare_sim(Node& n) {
  SimDetectorOptions o;
  const std::string p = "sim.";
  o.max_probability = declare_double(n, p + "max_probability", o.max_probability, 0.0, 1.0,
                                     "Detection probability of a perfect view");
  o.distance_full = declare_double(n, p + "distance_full", o.distance_full, 0.0, 100.0,
                                   "Metres up to which distance does not lower the probability");
  o.distance_zero = declare_double(n, p + "distance_zero", o.distance_zero, 0.0, 100.0,
                                   "Metres from which an object is never detected");
  o.angle_full = declare_double(n, p + "angle_full", o.angle_full, 0.0, 3.1416,
                                "Radians off the recognisable side with full probability");
  o.angle_zero = declare_double(n, p + "angle_zero", o.angle_zero, 0.0, 3.1416,
                                "Radians off the recognisable side from which it is never seen");
  o.visible_zero = declare_double(n, p + "visible_zero", o.visible_zero, 0.0, 1.0,
                                  "Visible fraction at and below which it is never detected");
  o.visible_full = declare_double(n, p + "visible_full", o.visible_full, 0.0, 1.0,
                                  "Visible fraction from which occlusion does not matter");
  o.area_zero = declare_double(n, p + "area_zero", o.area_zero, 1.0, 1e8,
                               "Visible pixels at and below which it is never detected");
  o.area_full = declare_double(n, p + "area_full", o.area_full, 1.0, 1e8,
                               "Visible pixels from which size does not matter");
  o.box_jitter = declare_double(n, p + "box_jitter", o.box_jitter, 0.0, 1.0,
                                "Std. dev. of each box edge, fraction of the box side");
  o.false_positives_per_frame =
      declare_double(n, p + "false_positives_per_frame", o.false_positives_per_frame, 0.0, 1000.0,
                     "Mean false positives per 640x480 pixels of image");
  o.false_positive_classes = declare_plain<std::vector<std::string>>(
      n, p + "false_positive_classes", o.false_positive_classes, "Classes of false positives");
  o.fp_min_size = declare_double(n, p + "fp_min_size", o.fp_min_size, 1.0, 1e5,
                                 "Pixels, smallest side of a false-positive box");
  o.fp_max_size = declare_double(n, p + "fp_max_size", o.fp_max_size, 1.0, 1e5,
                                 "Pixels, largest side of a false-positive box");
  o.fp_score_min = declare_double(n, p + "fp_score_min", o.fp_score_min, 0.0, 1.0,
                                  "Lowest false-positive score");
  o.fp_score_max = declare_double(n, p + "fp_score_max", o.fp_score_max, 0.0, 1.0,
                                  "Highest false-positive score");
  o.seed = static_cast<std::uint64_t>(
      declare_integer(n, p + "seed", static_cast<std::int64_t>(o.seed), 0,
                      std::numeric_limits<std::int64_t>::max(), "Seed of the detector's draws"));
  return o;
}

}  // namespace

class DetectorNode : public Node {
 public:
  explicit DetectorNode(const NodeOptions& options) : Node("detector", options) {
    std::vector<std::string> errors;
    options_.backend = declare_plain<std::string>(*this, "backend", options_.backend,
                                                  "Detector back-end: saliency | dnn | sim");
    options_.saliency = declare_saliency(*this, errors);
    options_.dnn = declare_dnn(*this, errors);
    options_.sim = declare_sim(*this);
    const double keep = declare_double(
        *this, "sim.ground_truth_keep", 120.0, 1.0, 3600.0,
        "Seconds of ground-truth frames kept (longer than a panorama's capture window)");
    const double wait =
        declare_double(*this, "sim.ground_truth_wait", 1.0, 0.0, 60.0,
                       "Seconds a panorama waits for the ground truth of its last frame");
    tiling_.tile_columns =
        declare_int(*this, "tiling.tile_columns", 0, 0, 1 << 20,
                    "Columns per tile for saliency and dnn; 0 = the whole panorama at once");
    tiling_.overlap_columns = declare_int(*this, "tiling.overlap_columns", 0, 0, 1 << 20,
                                          "Columns shared by neighbouring tiles");
    if (auto ok = tiling_.validate(); !ok) errors.push_back(ok.error().message);
    if (!errors.empty()) {
      for (std::string& e : errors) report_configuration_error(std::move(e));
      return;
    }
    auto made = make_detector(options_);
    if (!made) {
      report_configuration_error(made.error().message);
      return;
    }
    detector_ = std::move(*made);

    publisher_ =
        create_publisher<vision_msgs::msg::Detection2DArray>("detections", QoS::default_qos());
    panorama_subscription_ = create_subscription<vantage_msgs::msg::Panorama>(
        "panorama", QoS::default_qos(),
        [this](std::shared_ptr<const vantage_msgs::msg::Panorama> m) {
          on_panorama(std::move(m));
        });
    if (options_.backend == "sim") {
      ground_truth_ = std::make_unique<GroundTruthBuffer>(from_seconds(keep));
      ground_truth_subscription_ = create_subscription<vantage_msgs::msg::ObjectsInView>(
          "ground_truth/objects_in_view", QoS{}.keep_last(100),
          [this](const vantage_msgs::msg::ObjectsInView& m) { on_ground_truth(m); });
      wait_ = from_seconds(wait);
      if (wait_ > Duration(0)) {
        wait_timer_ = create_timer(std::max<Duration>(wait_ / 10, std::chrono::milliseconds(10)),
                                   [this] { release_waiting(0); });
      }
    }
    logger().info("detector '{}' on {}", options_.backend, panorama_subscription_->topic());
  }

 private:
  int object_index(const std::string& id) {
    const auto [it, inserted] = object_ids_.emplace(id, static_cast<int>(object_ids_.size()));
    return it->second;
  }

  void on_ground_truth(const vantage_msgs::msg::ObjectsInView& msg) {
    GroundTruthFrame frame;
    frame.stamp = convert::from_msg(msg.header().stamp());
    frame.objects.reserve(msg.objects().size());
    for (const vantage_msgs::msg::ObjectInView& o : msg.objects()) {
      frame.objects.push_back({convert::view_from_message(o, object_index(o.id())),
                               convert::world_box_from_message(o)});
    }
    ground_truth_->add(std::move(frame));
    release_waiting(0);
  }

  // Detects the waiting panoramas whose last frame's ground truth has arrived or whose wait is
  // over, oldest first; the first `force` of them in any case.
  void release_waiting(std::size_t force) {
    const std::optional<Time> newest = ground_truth_->newest();
    const Time t = now();
    while (!waiting_.empty()) {
      const Waiting& w = waiting_.front();
      const bool complete = newest && *newest >= convert::from_msg(w.panorama->end_stamp());
      if (force == 0 && !complete && t < w.deadline) break;
      if (force > 0) --force;
      const std::shared_ptr<const vantage_msgs::msg::Panorama> panorama = w.panorama;
      waiting_.pop_front();
      if (!complete) {
        logger().warn("panorama {}: ground truth up to its end did not arrive within {} s",
                      panorama->capture_id(), to_seconds(wait_));
      }
      detect(*panorama);
    }
  }

  void on_panorama(std::shared_ptr<const vantage_msgs::msg::Panorama> msg) {
    if (ground_truth_ && wait_ > Duration(0)) {
      const std::optional<Time> newest = ground_truth_->newest();
      if (!newest || *newest < convert::from_msg(msg->end_stamp()) || !waiting_.empty()) {
        waiting_.push_back({std::move(msg), now() + wait_});
        if (waiting_.size() > kMaxWaiting) release_waiting(waiting_.size() - kMaxWaiting);
        return;
      }
    }
    detect(*msg);
  }

  void detect(const vantage_msgs::msg::Panorama& msg) {
    DetectorResult<std::vector<Detection>> found = std::vector<Detection>{};
    std::size_t in_view = 0;
    if (ground_truth_) {
      const mapping::CylindricalProjection projection{static_cast<int>(msg.columns()),
                                                      static_cast<int>(msg.rows()), msg.top()};
      if (projection.columns <= 0 || projection.rows <= 0) {
        logger().warn("panorama {}: empty projection ({}x{}), skipped", msg.capture_id(),
                      projection.columns, projection.rows);
        return;
      }
      const Time from = convert::from_msg(msg.header().stamp());
      const Time to = convert::from_msg(msg.end_stamp());
      const std::vector<GroundTruthFrame> frames = ground_truth_->window(from, to);
      const std::vector<ObjectInView> truth =
          panorama_ground_truth(frames, projection, convert::to_eigen(msg.pose()), options_.sim);
      in_view = truth.size();
      if (frames.empty()) {
        logger().warn("panorama {}: no ground-truth frames between {} and {}", msg.capture_id(),
                      from.to_string(), to.to_string());
      }
      DetectorFrame frame;
      frame.size = cv::Size(projection.columns, projection.rows);
      frame.ground_truth = truth;
      found = detector_->detect(frame);
    } else {
      auto rgb = convert::from_message(msg.rgb());
      if (!rgb || rgb->type() != CV_8UC3 || msg.rgb().encoding() != "rgb8") {
        logger().warn("panorama {}: colour image unusable ({}), skipped", msg.capture_id(),
                      rgb ? "encoding " + msg.rgb().encoding() : rgb.error().message);
        return;
      }
      found = detect_panorama(*detector_, *rgb, tiling_);
    }
    if (!found) {
      logger().error("panorama {}: {} detector failed: {}", msg.capture_id(), options_.backend,
                     found.error().message);
      return;
    }
    publisher_->publish(
        convert::to_message(*found, msg.header(), fmt::format("{}-", msg.capture_id())));
    if (ground_truth_) {
      logger().info("panorama {}: {} detections ({} ground-truth objects in view)",
                    msg.capture_id(), found->size(), in_view);
    } else {
      logger().info("panorama {}: {} detections", msg.capture_id(), found->size());
    }
  }

  struct Waiting {
    std::shared_ptr<const vantage_msgs::msg::Panorama> panorama;
    Time deadline;
  };
  static constexpr std::size_t kMaxWaiting = 4;

  DetectorOptions options_;
  PanoramaTiling tiling_;
  std::unique_ptr<perception::Detector> detector_;
  std::unique_ptr<GroundTruthBuffer> ground_truth_;
  std::map<std::string, int> object_ids_;
  Duration wait_{0};
  std::deque<Waiting> waiting_;
  std::shared_ptr<Timer> wait_timer_;
  std::shared_ptr<Publisher<vision_msgs::msg::Detection2DArray>> publisher_;
  std::shared_ptr<Subscription<vantage_msgs::msg::Panorama>> panorama_subscription_;
  std::shared_ptr<Subscription<vantage_msgs::msg::ObjectsInView>> ground_truth_subscription_;
};

}  // namespace vantage::perception

VANTAGE_REGISTER_COMPONENT(vantage::perception::DetectorNode)
