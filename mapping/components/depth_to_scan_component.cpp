// vantage::mapping::DepthToScan: a laser scan from the rows around the centre of a registered
// depth image, as ROS depthimage_to_laserscan makes it (for a robot whose only range sensor is
// its RGB-D camera). See vantage/slam/depth_to_scan.hpp for the geometry.
//
// Subscribes  camera/depth_registered/image_raw (sensor_msgs/Image 16UC1 mm or 32FC1 m) and
//             camera/rgb/camera_info (the intrinsics the depth is registered to), sensor data QoS
// Publishes   scan (sensor_msgs/LaserScan, sensor data QoS, frame output_frame, the image's
//             stamp); one scan per depth image once camera info has arrived
// Parameters set at run time apply from the next depth image.

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/qos.hpp>
#include <vantage/slam/depth_to_scan.hpp>

#include <sensor_msgs/msg/camera_info.hpp>
#include <sensor_msgs/msg/image.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>

namespace vantage::mapping {

class DepthToScan : public Node {
 public:
  explicit DepthToScan(const NodeOptions& options) : Node("depth_to_scan", options) {
    // Settable at run time: the next depth image is converted with the new options.
    options_ =
        vantage::bind(*this, "", slam::DepthToScanOptions::schema(), slam::DepthToScanOptions{},
                      [this](const slam::DepthToScanOptions& o) { use(o); });
    if (!options_) return;
    auto converter = slam::DepthToScan::create(options_->get());
    if (!converter) {
      report_configuration_error(converter.error().message);
      return;
    }
    converter_.emplace(std::move(*converter));

    scan_pub_ = create_publisher<sensor_msgs::msg::LaserScan>("scan", QoS::sensor_data());
    info_sub_ = create_subscription<sensor_msgs::msg::CameraInfo>(
        "camera/rgb/camera_info", QoS::sensor_data(),
        [this](const sensor_msgs::msg::CameraInfo& info) {
          if (!camera_) logger().info("camera info received; converting depth images");
          camera_ = convert::pinhole(info);
        });
    depth_sub_ = create_subscription<sensor_msgs::msg::Image>(
        "camera/depth_registered/image_raw", QoS::sensor_data(),
        [this](const sensor_msgs::msg::Image& image) { on_depth(image); });
  }

 private:
  // Converts with `options` from the next image on (the binder checked them as create() does).
  void use(const slam::DepthToScanOptions& options) {
    auto converter = slam::DepthToScan::create(options);
    if (!converter) {
      logger().error("options not applied: {}", converter.error().message);
      return;
    }
    const std::lock_guard lock(mutex_);
    converter_.emplace(std::move(*converter));
  }

  void on_depth(const sensor_msgs::msg::Image& msg) {
    if (!camera_) {
      warn("depth image before any camera info: skipped");
      return;
    }
    auto depth = convert::from_message(msg);
    if (!depth) {
      warn("depth image with encoding '" + msg.encoding() + "' skipped: " + depth.error().message);
      return;
    }
    Result<slam::DepthScan, slam::DepthToScanError> scan = [&] {
      const std::lock_guard lock(mutex_);
      return converter_->convert(*depth, *camera_, convert::from_msg(msg.header().stamp()));
    }();
    if (!scan) {
      warn(scan.error().message);
      return;
    }
    scan_pub_->publish(convert::to_message(scan->scan, scan->frame_id, scan->scan_time));
  }

  // The 1st, 10th, 100th ... problem: a persistent fault does not flood the log.
  void warn(const std::string& what) {
    ++problems_;
    for (std::uint64_t p = 1; p <= problems_; p *= 10) {
      if (p == problems_) logger().warn("{} ({} so far)", what, problems_);
    }
  }

  std::mutex mutex_;  // converter_ is replaced when a parameter changes
  std::optional<slam::DepthToScan> converter_;
  std::optional<BoundOptions<slam::DepthToScanOptions>> options_;
  std::optional<PinholeCamera> camera_;
  std::uint64_t problems_ = 0;
  std::shared_ptr<Publisher<sensor_msgs::msg::LaserScan>> scan_pub_;
  std::shared_ptr<Subscription<sensor_msgs::msg::CameraInfo>> info_sub_;
  std::shared_ptr<Subscription<sensor_msgs::msg::Image>> depth_sub_;
};

}  // namespace vantage::mapping

VANTAGE_REGISTER_COMPONENT(vantage::mapping::DepthToScan)
