#pragma once
// ROS 2 names: resolution of relative and private topic names, validation, and their DDS
// spelling under rmw_fastrtps conventions (rt/, rq/, rr/; pkg::msg::dds_::Type_).

#include <string>
#include <string_view>
#include <vector>

#include <vantage/base/result.hpp>

namespace vantage {

enum class NameError { kInvalid };

struct Remapping {
  std::string from;  ///< a topic name as the node spells it, or its resolved form
  std::string to;
};

/// Resolves `name` for a node: "/abs" stays, "rel" -> "<ns>/rel", "~/p" -> "<ns>/<node>/p";
/// then the first matching remapping applies. Fails on names ROS 2 would reject.
Result<std::string, NameError> resolve_topic_name(std::string_view name, std::string_view node_name,
                                                  std::string_view node_namespace,
                                                  const std::vector<Remapping>& remappings = {});

/// "/scan" -> "rt/scan" (topics); services: "rq/<name>Request", "rr/<name>Reply".
std::string dds_topic_name(std::string_view ros_name);
std::string dds_request_topic(std::string_view service_name);
std::string dds_reply_topic(std::string_view service_name);
/// The ROS name of a DDS topic ("rt/scan" -> "/scan"), or "" when it is not a ROS topic.
std::string ros_topic_name(std::string_view dds_name);
/// "sensor_msgs::msg::dds_::LaserScan_" -> "sensor_msgs/msg/LaserScan"; other names unchanged.
std::string ros_type_name(std::string_view dds_type);

/// Joins a namespace and a name: ("/", "talker") -> "/talker", ("/robot", "slam") -> "/robot/slam".
std::string join_name(std::string_view ns, std::string_view name);

}  // namespace vantage
