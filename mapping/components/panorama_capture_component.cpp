// vantage::mapping::PanoramaCapture (node name panorama_capture): "capture here" as a service.
//
// Service ~/capture (vantage_msgs/srv/CapturePanorama): accepted unless a capture is running
// (refused: busy) or the requested angular_speed is out of range (0 = the angular_speed
// parameter; the sign chooses the direction). capture_id 0 = the next number of this node.
// While capturing, the node
//   - publishes cmd_vel (geometry_msgs/Twist) every control_period_s: turn in place;
//   - subscribes camera/rgb/image_raw (rgb8), camera/depth_registered/image_raw (16UC1, mm) and
//     camera/rgb/camera_info (sensor-data QoS; only during a capture, so that a lazy camera
//     renders only then), pairs colour and depth by stamp and stitches each pair with its pose
//     map_frame <- the images' frame at their stamp from TF (a frame waits up to
//     transform_timeout_s for it) into a PanoramaBuilder centred on the rotation axis
//     (base_frame at the first frame) at camera height;
//   - stops the base (a zero Twist) once the camera yaw swept 2 pi + its horizontal field of
//     view + sweep_margin, publishes the panorama on `panorama` (vantage_msgs/Panorama,
//     reliable) and writes it into output_directory as panorama_<capture_id>.json, _rgb.png and
//     _depth.png ("" = no files).
// What the caller sees, on panorama/status (vantage_msgs/PanoramaStatus, latched): CAPTURING when
// accepted, then DONE (the panorama is on `panorama`) or FAILED with the reason: no frame could
// be stitched for frame_timeout_s (no camera, or no transform), the turn took longer than
// capture_timeout_s, or a frame the builder rejects. A failed capture stops the base too.
// Parameters set at run time (all but control_period_s) apply from the next capture.

#include <cmath>
#include <deque>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/mapping/panorama.hpp>
#include <vantage/mapping/panorama_io.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/qos.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

#include <geometry_msgs/msg/twist.hpp>
#include <sensor_msgs/msg/camera_info.hpp>
#include <sensor_msgs/msg/image.hpp>
#include <vantage_msgs/msg/panorama.hpp>
#include <vantage_msgs/msg/panorama_status.hpp>
#include <vantage_msgs/srv/capture_panorama.hpp>

namespace vantage::mapping {

namespace {

using Status = vantage_msgs::msg::PanoramaStatus;
namespace status = vantage_msgs::msg::PanoramaStatus_Constants;
using ImagePtr = std::shared_ptr<const sensor_msgs::msg::Image>;

constexpr std::size_t kMaxUnpaired = 6;  // images waiting for their partner
constexpr std::size_t kMaxQueued = 32;   // pairs waiting for their transform (1 s at 30 Hz)
constexpr double kMinSpeed = 0.01;       // rad/s
constexpr double kMaxSpeed = 3.0;        // rad/s

// The yaw a camera covers beyond its optical axis on both sides together.
double horizontal_fov(const PinholeCamera& c) {
  return std::atan((c.cx + 0.5) / c.fx) + std::atan((c.width - 0.5 - c.cx) / c.fx);
}

// The capture's parameters: the turn, the frames, the panorama's options under their own names
// (its frame_id is map_frame), the timeouts and the output folder.
struct CaptureOptions {
  double angular_speed = 0.25;
  double control_period_s = 0.05;
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  PanoramaOptions panorama;
  double sweep_margin = 0.05;
  double frame_timeout_s = 3.0;
  double transform_timeout_s = 1.0;
  double capture_timeout_s = 0.0;
  std::string output_directory;

  Result<void, PanoramaError> validate() const {
    if (map_frame.empty() || base_frame.empty()) {
      return fail(PanoramaError::kInvalidOptions, "map_frame and base_frame must not be empty");
    }
    return {};
  }

  static const options::Schema<CaptureOptions>& schema() {
    using O = CaptureOptions;
    static const options::Schema<O> s = [] {
      constexpr double kPi = std::numbers::pi;
      options::Schema<O> s;
      s.add("angular_speed", &O::angular_speed, {kMinSpeed, kMaxSpeed}, "rad/s",
            "Speed of the turn when a request asks for 0 (the seed's)")
          .add("control_period_s", &O::control_period_s, {0.005, 0.4}, "s",
               "Time between cmd_vel messages while turning (below the base's command timeout)")
          .read_only()
          .add("map_frame", &O::map_frame, "Frame of the panorama poses")
          .add("base_frame", &O::base_frame, "Robot frame; its origin is the rotation axis")
          .nest("", &O::panorama, PanoramaOptions::schema())
          .add("sweep_margin", &O::sweep_margin, {0.0, kPi}, "rad",
               "Turn beyond 2 pi plus the camera's field of view")
          .add("frame_timeout_s", &O::frame_timeout_s, {0.1, 600.0}, "s",
               "Time without a stitched frame (no camera, no transform) before a capture fails")
          .add("transform_timeout_s", &O::transform_timeout_s, {0.0, 30.0}, "s",
               "Time a frame waits for its transform before it is dropped")
          .add("capture_timeout_s", &O::capture_timeout_s, {0.0, 3600.0}, "s",
               "Time a capture may take; 0 = 2 (3 pi + sweep_margin) / speed + frame_timeout_s")
          .add("output_directory", &O::output_directory,
               "Folder for the panorama files; \"\" = none");
      return s;
    }();
    return s;
  }
};

}  // namespace

class PanoramaCapture : public Node {
 public:
  explicit PanoramaCapture(const NodeOptions& options);
  ~PanoramaCapture() override;

 private:
  struct Pending {
    Time stamp;
    std::string frame_id;
    ImagePtr rgb;
    ImagePtr depth;
  };

  void on_capture(const vantage_msgs::srv::CapturePanorama::Request& request,
                  vantage_msgs::srv::CapturePanorama::Response& response);
  void on_image(ImagePtr image, bool is_depth);
  void process_frames();
  bool stitch(const Pending& pending, const Eigen::Isometry3d& camera_pose);
  void on_control();
  void complete();
  void abort(const std::string& reason);
  void finish_capture();
  void stop_base();
  void publish_status(std::uint8_t state, const std::string& message,
                      const std::string& files = "");

  // Configuration: the parameters as they are now, and as the latest capture took them.
  std::optional<BoundOptions<CaptureOptions>> options_;
  CaptureOptions config_;
  Duration frame_timeout_{0};
  Duration transform_timeout_{0};
  std::filesystem::path output_directory_;

  tf::TransformBuffer buffer_;
  std::unique_ptr<tf::TransformListener> listener_;
  std::shared_ptr<Publisher<geometry_msgs::msg::Twist>> cmd_publisher_;
  std::shared_ptr<Publisher<vantage_msgs::msg::Panorama>> panorama_publisher_;
  std::shared_ptr<Publisher<Status>> status_publisher_;
  std::shared_ptr<ServiceServer<vantage_msgs::srv::CapturePanorama>> service_;
  std::shared_ptr<Timer> control_timer_;

  // The capture in progress.
  bool capturing_ = false;
  std::uint64_t capture_id_ = 0;
  std::uint64_t last_id_ = 0;
  double speed_ = 0.0;
  Time started_;
  Time last_progress_;
  Duration capture_timeout_{0};
  std::optional<PinholeCamera> camera_;
  std::optional<PanoramaBuilder> builder_;
  double target_sweep_ = 0.0;
  std::deque<ImagePtr> unpaired_rgb_, unpaired_depth_;
  std::deque<Pending> queued_;
  std::uint64_t frames_received_ = 0;
  std::uint64_t frames_without_transform_ = 0;
  std::string transform_error_;  // the latest, for the failure message
  std::shared_ptr<Subscription<sensor_msgs::msg::Image>> rgb_subscription_;
  std::shared_ptr<Subscription<sensor_msgs::msg::Image>> depth_subscription_;
  std::shared_ptr<Subscription<sensor_msgs::msg::CameraInfo>> info_subscription_;
};

PanoramaCapture::PanoramaCapture(const NodeOptions& options) : Node("panorama_capture", options) {
  options_ = vantage::bind(*this, "", CaptureOptions::schema(), CaptureOptions{},
                           [this](const CaptureOptions&) {
                             logger().info("parameters changed; they apply from the next capture");
                           });
  if (!options_) return;
  config_ = options_->get();

  listener_ = std::make_unique<tf::TransformListener>(*this, buffer_);
  cmd_publisher_ = create_publisher<geometry_msgs::msg::Twist>("cmd_vel", QoS::default_qos());
  panorama_publisher_ =
      create_publisher<vantage_msgs::msg::Panorama>("panorama", QoS{}.reliable().keep_last(4));
  status_publisher_ = create_publisher<Status>("panorama/status", QoS::latched());
  service_ = create_service<vantage_msgs::srv::CapturePanorama>(
      "~/capture", [this](const auto& request, auto& response) { on_capture(request, response); });
  control_timer_ = create_timer(from_seconds(config_.control_period_s), [this] { on_control(); });
  logger().info("panorama capture ready: {} columns, {:.2f} rad/s by default, files {}",
                config_.panorama.columns, config_.angular_speed,
                config_.output_directory.empty() ? "off" : config_.output_directory);
}

PanoramaCapture::~PanoramaCapture() {
  if (capturing_) stop_base();
}

void PanoramaCapture::on_capture(const vantage_msgs::srv::CapturePanorama::Request& request,
                                 vantage_msgs::srv::CapturePanorama::Response& response) {
  if (capturing_) {
    response.accepted(false);
    response.message(fmt::format("busy with capture {}", capture_id_));
    logger().warn("refused capture {}: busy with capture {}", request.capture_id(), capture_id_);
    return;
  }
  const CaptureOptions next = options_->get();
  const double speed =
      request.angular_speed() == 0.0 ? next.angular_speed : request.angular_speed();
  if (!(std::abs(speed) >= kMinSpeed && std::abs(speed) <= kMaxSpeed)) {
    response.accepted(false);
    response.message(fmt::format("angular_speed {} rad/s is outside [{}, {}] (0 = {})", speed,
                                 kMinSpeed, kMaxSpeed, next.angular_speed));
    logger().warn("refused capture {}: {}", request.capture_id(), response.message());
    return;
  }
  config_ = next;
  config_.panorama.frame_id = config_.map_frame;
  frame_timeout_ = from_seconds(config_.frame_timeout_s);
  transform_timeout_ = from_seconds(config_.transform_timeout_s);
  output_directory_ = config_.output_directory;
  capture_id_ = request.capture_id() != 0 ? request.capture_id() : last_id_ + 1;
  last_id_ = std::max(last_id_, capture_id_);
  capturing_ = true;
  speed_ = speed;
  started_ = now();
  last_progress_ = started_;
  builder_.reset();
  camera_.reset();
  target_sweep_ = 0.0;
  frames_received_ = 0;
  frames_without_transform_ = 0;
  transform_error_.clear();
  // Twice the turn (the camera's field of view is not known yet: take pi, wider than any the
  // builder accepts), plus the wait for a first frame.
  capture_timeout_ =
      config_.capture_timeout_s > 0.0
          ? from_seconds(config_.capture_timeout_s)
          : from_seconds(2.0 * (3.0 * std::numbers::pi + config_.sweep_margin) / std::abs(speed)) +
                frame_timeout_;

  rgb_subscription_ = create_subscription<sensor_msgs::msg::Image>(
      "camera/rgb/image_raw", QoS::sensor_data(),
      [this](ImagePtr m) { on_image(std::move(m), false); });
  depth_subscription_ = create_subscription<sensor_msgs::msg::Image>(
      "camera/depth_registered/image_raw", QoS::sensor_data(),
      [this](ImagePtr m) { on_image(std::move(m), true); });
  info_subscription_ = create_subscription<sensor_msgs::msg::CameraInfo>(
      "camera/rgb/camera_info", QoS::sensor_data(),
      [this](const sensor_msgs::msg::CameraInfo& m) { camera_ = convert::pinhole(m); });

  response.accepted(true);
  response.message(fmt::format("capture {} started at {:.2f} rad/s", capture_id_, speed_));
  logger().info("capture {}: turning at {:.2f} rad/s", capture_id_, speed_);
  publish_status(status::CAPTURING, response.message());
  on_control();
}

void PanoramaCapture::on_image(ImagePtr image, bool is_depth) {
  if (!capturing_) return;
  std::deque<ImagePtr>& mine = is_depth ? unpaired_depth_ : unpaired_rgb_;
  std::deque<ImagePtr>& other = is_depth ? unpaired_rgb_ : unpaired_depth_;
  const Time stamp = convert::from_msg(image->header().stamp());
  for (auto it = other.begin(); it != other.end(); ++it) {
    if (convert::from_msg((*it)->header().stamp()) != stamp) continue;
    Pending pair{stamp, image->header().frame_id(), is_depth ? *it : image, is_depth ? image : *it};
    other.erase(it);
    ++frames_received_;
    queued_.push_back(std::move(pair));
    if (queued_.size() > kMaxQueued) {
      transform_error_ = fmt::format("{} frames queued waiting for {} <- {}", kMaxQueued,
                                     config_.map_frame, queued_.front().frame_id);
      queued_.pop_front();
      ++frames_without_transform_;
    }
    process_frames();
    return;
  }
  mine.push_back(std::move(image));
  if (mine.size() > kMaxUnpaired) mine.pop_front();
}

void PanoramaCapture::process_frames() {
  while (capturing_ && !queued_.empty()) {
    const Pending& front = queued_.front();
    if (!camera_) return;  // camera_info comes with the images
    auto pose = buffer_.lookup(config_.map_frame, front.frame_id, front.stamp);
    if (!pose) {
      const tf::TfError code = pose.error().code;
      const bool may_arrive = code == tf::TfError::kExtrapolationFuture ||
                              code == tf::TfError::kUnknownFrame ||
                              code == tf::TfError::kNotConnected;
      if (may_arrive && now() - front.stamp <= transform_timeout_) return;
      ++frames_without_transform_;
      transform_error_ = pose.error().message;
      if (frames_without_transform_ == 1) {
        logger().warn("capture {}: dropping frames without a transform: {}", capture_id_,
                      pose.error().message);
      }
      queued_.pop_front();
      continue;
    }
    const Pending pending = std::move(queued_.front());
    queued_.pop_front();
    if (!stitch(pending, *pose)) return;
  }
}

bool PanoramaCapture::stitch(const Pending& pending, const Eigen::Isometry3d& camera_pose) {
  if (!builder_) {
    auto base = buffer_.lookup(config_.map_frame, config_.base_frame, pending.stamp);
    if (!base) {
      ++frames_without_transform_;
      transform_error_ = base.error().message;
      return true;
    }
    const Pose2 axis = Pose2::from_isometry3(*base);
    const Eigen::Isometry3d centre =
        Eigen::Translation3d(axis.x, axis.y, camera_pose.translation().z()) *
        Eigen::AngleAxisd(axis.yaw, Eigen::Vector3d::UnitZ());
    auto builder = PanoramaBuilder::create(*camera_, centre, config_.panorama);
    if (!builder) {
      abort(builder.error().message);
      return false;
    }
    builder_ = std::move(*builder);
    target_sweep_ = 2.0 * std::numbers::pi + horizontal_fov(*camera_) + config_.sweep_margin;
  }
  // Most frames of a turn fall within min_frame_spacing of the last one used: count their turn
  // and leave their images unconverted.
  if (!builder_->would_use(camera_pose)) {
    builder_->skip_frame(pending.stamp, camera_pose);
    last_progress_ = now();
    if (builder_->swept_yaw() >= target_sweep_) {
      complete();
      return false;
    }
    return true;
  }
  auto rgb = convert::from_message(*pending.rgb);
  auto depth = convert::from_message(*pending.depth);
  if (!rgb || !depth || pending.rgb->encoding() != "rgb8" || pending.depth->encoding() != "16UC1") {
    abort(fmt::format(
        "camera images must be rgb8 and 16UC1 (mm), got {} and {}{}", pending.rgb->encoding(),
        pending.depth->encoding(),
        !rgb ? ": " + rgb.error().message : (!depth ? ": " + depth.error().message : "")));
    return false;
  }
  RgbdFrame frame{pending.stamp, camera_pose, std::move(*rgb), std::move(*depth)};
  auto added = builder_->add_frame(frame);
  if (!added) {
    abort(added.error().message);
    return false;
  }
  last_progress_ = now();
  if (builder_->swept_yaw() >= target_sweep_) {
    complete();
    return false;
  }
  return true;
}

void PanoramaCapture::on_control() {
  if (!capturing_) return;
  process_frames();
  if (!capturing_) return;
  const Time t = now();
  if (t - last_progress_ > frame_timeout_) {
    abort(fmt::format(
        "no camera frame could be stitched for {:.1f} s ({} frames received, {} without a "
        "transform{}; camera_info {})",
        to_seconds(t - last_progress_), frames_received_, frames_without_transform_,
        transform_error_.empty() ? "" : ", latest: " + transform_error_,
        camera_ ? "received" : "missing"));
    return;
  }
  if (t - started_ > capture_timeout_) {
    abort(fmt::format("the turn did not complete in {:.1f} s (swept {:.2f} of {:.2f} rad)",
                      to_seconds(t - started_), builder_ ? builder_->swept_yaw() : 0.0,
                      target_sweep_));
    return;
  }
  geometry_msgs::msg::Twist twist;
  twist.angular().z(speed_);
  cmd_publisher_->publish(std::move(twist));
}

void PanoramaCapture::complete() {
  stop_base();
  auto panorama = builder_->finish();
  if (!panorama) {
    abort(panorama.error().message);
    return;
  }
  auto message = convert::to_message(*panorama, capture_id_);
  if (!message) {
    abort(message.error().message);
    return;
  }
  panorama_publisher_->publish(std::move(*message));
  std::string files;
  std::string note;
  if (!output_directory_.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(output_directory_, ec);
    auto saved =
        save_panorama(*panorama, output_directory_ / fmt::format("panorama_{:04d}", capture_id_));
    if (saved) {
      files = saved->metadata.string();
    } else {
      note = "; not saved: " + saved.error().message;
      logger().error("capture {}: {}", capture_id_, saved.error().message);
    }
  }
  const std::string text =
      fmt::format("capture {}: {} frames over {:.2f} rad in {:.1f} s{}{}", capture_id_,
                  panorama->frame_count, builder_->swept_yaw(), to_seconds(now() - started_),
                  files.empty() ? "" : ", saved as " + files, note);
  logger().info("{}", text);
  publish_status(status::DONE, text, files);
  finish_capture();
}

void PanoramaCapture::abort(const std::string& reason) {
  stop_base();
  logger().error("capture {} failed: {}", capture_id_, reason);
  publish_status(status::FAILED, reason);
  finish_capture();
}

void PanoramaCapture::finish_capture() {
  capturing_ = false;
  rgb_subscription_.reset();
  depth_subscription_.reset();
  info_subscription_.reset();
  unpaired_rgb_.clear();
  unpaired_depth_.clear();
  queued_.clear();
}

void PanoramaCapture::stop_base() {
  cmd_publisher_->publish(geometry_msgs::msg::Twist{});
}

void PanoramaCapture::publish_status(std::uint8_t state, const std::string& message,
                                     const std::string& files) {
  Status s;
  s.header().stamp(convert::to_time_msg(now()));
  s.header().frame_id(config_.map_frame);
  s.capture_id(capture_id_);
  s.state(state);
  s.message(message);
  s.frame_count(builder_ ? static_cast<std::uint32_t>(builder_->frames_used()) : 0);
  s.swept_angle(builder_ ? builder_->swept_yaw() : 0.0);
  s.files(files);
  status_publisher_->publish(std::move(s));
}

}  // namespace vantage::mapping

VANTAGE_REGISTER_COMPONENT(vantage::mapping::PanoramaCapture)
