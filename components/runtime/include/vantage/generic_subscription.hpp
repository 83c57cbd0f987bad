#pragma once
// A subscription to a topic of any type, delivering the serialized samples (encapsulation
// header + CDR) as they were on the wire: for tools (topic echo and hz, recording).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <vantage/detail/entities.hpp>

namespace vantage {

class GenericSubscription : public detail::Waitable {
 public:
  using Callback =
      std::function<void(std::shared_ptr<const std::vector<std::uint8_t>>, const MessageInfo&)>;

  /// `dds_type` is the DDS type name ("sensor_msgs::msg::dds_::LaserScan_"). Throws
  /// std::runtime_error when DDS is unavailable or the topic cannot be created.
  GenericSubscription(Node& node, const std::string& topic, const std::string& dds_type,
                      const QoS& qos, Callback callback);
  ~GenericSubscription() override;

  bool has_work() const override;
  bool execute() override;
  std::uint64_t received_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Creates one and registers it with the node's executor.
std::shared_ptr<GenericSubscription> create_generic_subscription(
    Node& node, const std::string& topic, const std::string& dds_type, const QoS& qos,
    GenericSubscription::Callback callback);

}  // namespace vantage
