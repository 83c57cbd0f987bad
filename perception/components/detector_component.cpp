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
// what has arrived. The tiling (tiling.*) may be set at run time; the other parameters are
// fixed when the node starts.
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

#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/perception/convert/detection.hpp>
#include <vantage/perception/detector_factory.hpp>
#include <vantage/perception/panorama_detection.hpp>

#include <vantage_msgs/msg/objects_in_view.hpp>
#include <vantage_msgs/msg/panorama.hpp>
#include <vision_msgs/msg/detection2_d_array.hpp>

namespace vantage::perception {
namespace {

// The detector's parameters: the library's options (backend, saliency.*, dnn.*, sim.*), dnn.mean
// as the list parameters carry it, and the ground-truth buffer of the sim back-end.
struct Options {
  DetectorOptions detector;
  std::vector<double> dnn_mean = {0.0, 0.0, 0.0};  ///< DnnOptions::mean (3 or 4 values)
  double ground_truth_keep = 120.0;                ///< seconds
  double ground_truth_wait = 1.0;                  ///< seconds

  DetectorResult<void> validate() const {
    if (dnn_mean.size() != 3 && dnn_mean.size() != 4) {
      return fail(DetectorError::kInvalidOptions, "dnn.mean must have 3 values, got {}",
                  dnn_mean.size());
    }
    return {};
  }

  /// The detector's options with dnn.mean applied.
  DetectorOptions detector_options() const {
    DetectorOptions d = detector;
    const std::vector<double>& m = dnn_mean;
    d.dnn.mean = cv::Scalar(m[0], m[1], m[2], m.size() == 4 ? m[3] : 0.0);
    return d;
  }

  static const options::Schema<Options>& schema() {
    static const options::Schema<Options> s = [] {
      options::Schema<Options> o;
      o.nest("", &Options::detector, DetectorOptions::schema())
          .add("dnn.mean", &Options::dnn_mean, "",
               "Subtracted per channel (3 values, network channel order)")
          .add("sim.ground_truth_keep", &Options::ground_truth_keep, {1.0, 3600.0}, "s",
               "Ground-truth frames kept (longer than a panorama's capture window)")
          .add("sim.ground_truth_wait", &Options::ground_truth_wait, {0.0, 60.0}, "s",
               "Time a panorama waits for the ground truth of its last frame");
      return o;
    }();
    return s;
  }
};

}  // namespace

class DetectorNode : public Node {
 public:
  explicit DetectorNode(const NodeOptions& options) : Node("detector", options) {
    // The detector is built once: its options are fixed. The tiling is read at every panorama
    // and may change at run time.
    const auto bound = vantage::bind(*this, "", Options::schema());
    tiling_ = vantage::bind(*this, "tiling", PanoramaTiling::schema(), PanoramaTiling{},
                            [this](const PanoramaTiling& t) {
                              logger().info("tiling: {} columns per tile, {} shared",
                                            t.tile_columns, t.overlap_columns);
                            });
    if (!bound || !tiling_) return;
    const Options o = bound->get();
    options_ = o.detector_options();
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
      ground_truth_ = std::make_unique<GroundTruthBuffer>(from_seconds(o.ground_truth_keep));
      ground_truth_subscription_ = create_subscription<vantage_msgs::msg::ObjectsInView>(
          "ground_truth/objects_in_view", QoS{}.keep_last(100),
          [this](const vantage_msgs::msg::ObjectsInView& m) { on_ground_truth(m); });
      wait_ = from_seconds(o.ground_truth_wait);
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
      found = detect_panorama(*detector_, *rgb, tiling_->get());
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
  std::optional<BoundOptions<PanoramaTiling>> tiling_;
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
