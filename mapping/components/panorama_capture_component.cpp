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

#include <cmath>
#include <deque>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/mapping/panorama.hpp>
#include <vantage/mapping/panorama_io.hpp>
#include <vantage/qos.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

#include "parameters.hpp"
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

  // Configuration.
  double default_speed_ = 0.25;
  Duration control_period_{0};
  std::string map_frame_;
  std::string base_frame_;
  PanoramaOptions panorama_options_;
  double sweep_margin_ = 0.0;
  Duration frame_timeout_{0};
  Duration transform_timeout_{0};
  double capture_timeout_s_ = 0.0;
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
  using detail::declare_bool;
  using detail::declare_double;
  using detail::declare_int;
  using detail::declare_string;
  constexpr double kPi = std::numbers::pi;
  default_speed_ = declare_double(*this, "angular_speed", 0.25, kMinSpeed, kMaxSpeed,
                                  "rad/s of the turn when a request asks for 0 (the seed's)");
  control_period_ = from_seconds(
      declare_double(*this, "control_period_s", 0.05, 0.005, 0.4,
                     "Seconds between cmd_vel messages while turning (below the base's "
                     "command timeout)"));
  map_frame_ = declare_string(*this, "map_frame", "map", "Frame of the panorama poses");
  base_frame_ = declare_string(*this, "base_frame", "base_link",
                               "Robot frame; its origin is the rotation axis");
  PanoramaOptions& p = panorama_options_;
  p.columns = static_cast<int>(
      declare_int(*this, "columns", p.columns, 8, 65536, "Panorama pixels over 360 degrees"));
  p.elevation_min = declare_double(*this, "elevation_min", p.elevation_min, -1.4, 1.4,
                                   "Radians; lower edge of the panorama");
  p.elevation_max = declare_double(*this, "elevation_max", p.elevation_max, -1.4, 1.4,
                                   "Radians; upper edge of the panorama");
  p.min_depth = declare_double(*this, "min_depth", p.min_depth, 0.0, 30.0,
                               "Metres along the optical axis; nearer readings are dropped");
  p.max_depth = declare_double(*this, "max_depth", p.max_depth, 0.0, 30.0,
                               "Metres along the optical axis; farther readings are dropped");
  p.fusion_tolerance =
      declare_double(*this, "fusion_tolerance", p.fusion_tolerance, 0.0, 0.49,
                     "Relative depth band within which samples of one panorama pixel are averaged");
  p.min_frame_spacing = declare_double(*this, "min_frame_spacing", p.min_frame_spacing, 0.0, kPi,
                                       "Radians of camera yaw between stitched frames (0 = all)");
  p.fill_holes = declare_bool(*this, "fill_holes", p.fill_holes,
                              "Fill single-pixel gaps between two agreeing neighbours");
  sweep_margin_ = declare_double(*this, "sweep_margin", 0.05, 0.0, kPi,
                                 "Radians turned beyond 2 pi plus the camera's field of view");
  frame_timeout_ = from_seconds(declare_double(
      *this, "frame_timeout_s", 3.0, 0.1, 600.0,
      "Seconds without a stitched frame (no camera, no transform) before a capture fails"));
  transform_timeout_ =
      from_seconds(declare_double(*this, "transform_timeout_s", 1.0, 0.0, 30.0,
                                  "Seconds a frame waits for its transform before it is dropped"));
  capture_timeout_s_ = declare_double(
      *this, "capture_timeout_s", 0.0, 0.0, 3600.0,
      "Seconds a capture may take; 0 = 2 (3 pi + sweep_margin) / speed + frame_timeout_s");
  output_directory_ =
      declare_string(*this, "output_directory", "", "Folder for the panorama files; \"\" = none");
  p.frame_id = map_frame_;

  bool ok = true;
  if (auto valid = validate(p); !valid) {
    report_configuration_error(valid.error().message);
    ok = false;
  }
  if (map_frame_.empty() || base_frame_.empty()) {
    report_configuration_error("map_frame and base_frame must not be empty");
    ok = false;
  }
  if (!ok) return;

  listener_ = std::make_unique<tf::TransformListener>(*this, buffer_);
  cmd_publisher_ = create_publisher<geometry_msgs::msg::Twist>("cmd_vel", QoS::default_qos());
  panorama_publisher_ =
      create_publisher<vantage_msgs::msg::Panorama>("panorama", QoS{}.reliable().keep_last(4));
  status_publisher_ = create_publisher<Status>("panorama/status", QoS::latched());
  service_ = create_service<vantage_msgs::srv::CapturePanorama>(
      "~/capture", [this](const auto& request, auto& response) { on_capture(request, response); });
  control_timer_ = create_timer(control_period_, [this] { on_control(); });
  logger().info("panorama capture ready: {} columns, {:.2f} rad/s by default, files {}", p.columns,
                default_speed_, output_directory_.empty() ? "off" : output_directory_.string());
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
  const double speed = request.angular_speed() == 0.0 ? default_speed_ : request.angular_speed();
  if (!(std::abs(speed) >= kMinSpeed && std::abs(speed) <= kMaxSpeed)) {
    response.accepted(false);
    response.message(fmt::format("angular_speed {} rad/s is outside [{}, {}] (0 = {})", speed,
                                 kMinSpeed, kMaxSpeed, default_speed_));
    logger().warn("refused capture {}: {}", request.capture_id(), response.message());
    return;
  }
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
      capture_timeout_s_ > 0.0
          ? from_seconds(capture_timeout_s_)
          : from_seconds(2.0 * (3.0 * std::numbers::pi + sweep_margin_) / std::abs(speed)) +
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
                                     map_frame_, queued_.front().frame_id);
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
    auto pose = buffer_.lookup(map_frame_, front.frame_id, front.stamp);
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
    auto base = buffer_.lookup(map_frame_, base_frame_, pending.stamp);
    if (!base) {
      ++frames_without_transform_;
      transform_error_ = base.error().message;
      return true;
    }
    const Pose2 axis = Pose2::from_isometry3(*base);
    const Eigen::Isometry3d centre =
        Eigen::Translation3d(axis.x, axis.y, camera_pose.translation().z()) *
        Eigen::AngleAxisd(axis.yaw, Eigen::Vector3d::UnitZ());
    auto builder = PanoramaBuilder::create(*camera_, centre, panorama_options_);
    if (!builder) {
      abort(builder.error().message);
      return false;
    }
    builder_ = std::move(*builder);
    target_sweep_ = 2.0 * std::numbers::pi + horizontal_fov(*camera_) + sweep_margin_;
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
  s.header().frame_id(map_frame_);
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
