#pragma once
// What is on the DDS domain: topics with their types, publishers and subscriptions, as seen by
// this context's participant (plus its own endpoints), in ROS 2 names.

#include <cstdint>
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

/// What this process wrote to DDS on a topic for subscribers in other processes since it
/// started: samples and their serialized bytes, counted once per sample however many
/// subscribers read it (resends, history sent to late joiners and the protocol's own traffic
/// excluded).
struct TopicTraffic {
  std::string name;  ///< ROS name ("/scan")
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
};

/// Per topic, by bytes (largest first); empty without DDS.
std::vector<TopicTraffic> dds_written(Context& context);

/// Topics currently known (services' rq/rr topics excluded), sorted by name.
std::vector<TopicEndpoints> graph_topics(Context& context);
/// Services (from rq/<name>Request topics), sorted by name.
std::vector<std::string> graph_services(Context& context);

}  // namespace vantage
