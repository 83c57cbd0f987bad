// Logs every std_msgs/String received on `chatter`.

#include <std_msgs/msg/string.hpp>

#include <vantage/component.hpp>

namespace vantage::demo {

class Listener : public Node {
 public:
  explicit Listener(const NodeOptions& options) : Node("listener", options) {
    subscription_ = create_subscription<std_msgs::msg::String>(
        "chatter", QoS::default_qos(),
        [this](const std_msgs::msg::String& m) { logger().info("I heard: [{}]", m.data()); });
  }

 private:
  std::shared_ptr<Subscription<std_msgs::msg::String>> subscription_;
};

}  // namespace vantage::demo

VANTAGE_REGISTER_COMPONENT(vantage::demo::Listener)
