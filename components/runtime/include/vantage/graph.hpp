#pragma once
// What is on the DDS domain: topics with their types, publishers and subscriptions, as seen by
// this context's participant (plus its own endpoints), in ROS 2 names.

#include <string>
#include <vector>

#include <vantage/context.hpp>
#include <vantage/qos.hpp>

namespace vantage {

struct TopicEndpoints {
  std::string name;                ///< ROS name ("/scan")
  std::vector<std::string> types;  ///< ROS type names ("sensor_msgs/msg/LaserScan"); >1 is a conflict
  std::vector<std::string> dds_types;
  std::vector<QoS> publishers;     ///< offered QoS of each publisher
  std::vector<QoS> subscriptions;  ///< requested QoS of each subscription
};

/// Topics currently known (services' rq/rr topics excluded), sorted by name.
std::vector<TopicEndpoints> graph_topics(Context& context);
/// Services (from rq/<name>Request topics), sorted by name.
std::vector<std::string> graph_services(Context& context);

}  // namespace vantage
