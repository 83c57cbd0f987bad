#pragma once
// Every interface type compiled into the program (generated list), with lookups by name.

#include <string_view>
#include <vector>

#include <vantage/serialization/type_ops.hpp>

namespace vantage {

/// The TypeOps of every message, service request and service response type.
const std::vector<const TypeOps*>& all_message_types();

/// The TypeOps for a DDS type name ("sensor_msgs::msg::dds_::LaserScan_") or a ROS type name
/// ("sensor_msgs/msg/LaserScan"); nullptr when unknown.
inline const TypeOps* find_message_type(std::string_view name) {
  for (const TypeOps* ops : all_message_types()) {
    if (ops->dds_type == name || ops->ros_type == name) return ops;
  }
  return nullptr;
}

}  // namespace vantage
