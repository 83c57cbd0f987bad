// vantage::mapping::DepthToScan: a laser scan from the rows around the centre of a registered
// depth image, as ROS depthimage_to_laserscan makes it (for a robot whose only range sensor is
// its RGB-D camera). See vantage/slam/depth_to_scan.hpp for the geometry.
//
// Subscribes  camera/depth_registered/image_raw (sensor_msgs/Image 16UC1 mm or 32FC1 m) and
//             camera/rgb/camera_info (the intrinsics the depth is registered to), sensor data QoS
// Publishes   scan (sensor_msgs/LaserScan, sensor data QoS, frame output_frame, the image's
//             stamp); one scan per depth image once camera info has arrived

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/qos.hpp>
#include <vantage/slam/depth_to_scan.hpp>

#include <sensor_msgs/msg/camera_info.hpp>
#include <sensor_msgs/msg/image.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>

namespace vantage::mapping {

class DepthToScan : public Node {
 public:
  explicit DepthToScan(const NodeOptions& options) : Node("depth_to_scan", options) {
    slam::DepthToScanOptions o;
    ParameterDescriptor height_d;
    height_d.description = "Image rows used for the scan, centred on the principal point";
    height_d.integer_range = IntegerRange{1, 10000, 0};
    o.scan_height =
        static_cast<int>(declare_parameter<std::int64_t>("scan_height", o.scan_height, height_d));
    ParameterDescriptor time_d;
    time_d.description = "Seconds between scans (LaserScan.scan_time)";
    time_d.floating_point_range = FloatingPointRange{0.0, 10.0, 0.0};
    o.scan_time = declare_parameter<double>("scan_time", o.scan_time, time_d);
    ParameterDescriptor min_d;
    min_d.description = "Shortest range kept, metres";
    min_d.floating_point_range = FloatingPointRange{0.0, 1000.0, 0.0};
    o.range_min = declare_parameter<double>("range_min", o.range_min, min_d);
    ParameterDescriptor max_d;
    max_d.description = "Longest range kept, metres";
    max_d.floating_point_range = FloatingPointRange{0.0, 1000.0, 0.0};
    o.range_max = declare_parameter<double>("range_max", o.range_max, max_d);
    ParameterDescriptor frame_d;
    frame_d.description =
        "Frame of the scan: at the optical centre, x along the optical axis, z up";
    o.output_frame = declare_parameter<std::string>("output_frame", o.output_frame, frame_d);

    auto converter = slam::DepthToScan::create(o);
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
    auto scan = converter_->convert(*depth, *camera_, convert::from_msg(msg.header().stamp()));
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

  std::optional<slam::DepthToScan> converter_;
  std::optional<PinholeCamera> camera_;
  std::uint64_t problems_ = 0;
  std::shared_ptr<Publisher<sensor_msgs::msg::LaserScan>> scan_pub_;
  std::shared_ptr<Subscription<sensor_msgs::msg::CameraInfo>> info_sub_;
  std::shared_ptr<Subscription<sensor_msgs::msg::Image>> depth_sub_;
};

}  // namespace vantage::mapping

VANTAGE_REGISTER_COMPONENT(vantage::mapping::DepthToScan)
