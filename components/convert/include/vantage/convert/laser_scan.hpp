#pragma once
// sensor_msgs/LaserScan <-> vantage::PlanarScan (same meaning; frame in the message header).

#include <string>

#include <sensor_msgs/msg/laser_scan.hpp>

#include <vantage/base/planar_scan.hpp>

namespace vantage::convert {

PlanarScan from_message(const sensor_msgs::msg::LaserScan& msg);
sensor_msgs::msg::LaserScan to_message(const PlanarScan& scan, const std::string& frame_id,
                                       double scan_time_s);

}  // namespace vantage::convert
