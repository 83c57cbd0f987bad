#include <vantage/convert/laser_scan.hpp>

#include <vantage/convert/geometry.hpp>

namespace vantage::convert {

PlanarScan from_message(const sensor_msgs::msg::LaserScan& msg) {
  PlanarScan s;
  s.stamp = from_msg(msg.header().stamp());
  s.angle_min = msg.angle_min();
  s.angle_increment = msg.angle_increment();
  s.time_increment = msg.time_increment();
  s.range_min = msg.range_min();
  s.range_max = msg.range_max();
  s.ranges = msg.ranges();
  s.intensities = msg.intensities();
  return s;
}

sensor_msgs::msg::LaserScan to_message(const PlanarScan& scan, const std::string& frame_id,
                                       double scan_time_s) {
  sensor_msgs::msg::LaserScan m;
  m.header().stamp(to_time_msg(scan.stamp));
  m.header().frame_id(frame_id);
  m.angle_min(static_cast<float>(scan.angle_min));
  m.angle_increment(static_cast<float>(scan.angle_increment));
  m.angle_max(static_cast<float>(scan.angle_min + scan.angle_increment *
                                                      static_cast<double>(scan.ranges.empty() ? 0 : scan.ranges.size() - 1)));
  m.time_increment(static_cast<float>(scan.time_increment));
  m.scan_time(static_cast<float>(scan_time_s));
  m.range_min(static_cast<float>(scan.range_min));
  m.range_max(static_cast<float>(scan.range_max));
  m.ranges(scan.ranges);
  m.intensities(scan.intensities);
  return m;
}

}  // namespace vantage::convert
