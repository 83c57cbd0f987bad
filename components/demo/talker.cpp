// Publishes std_msgs/String "<message>: <count>" on `chatter` every `period_s` seconds.

#include <std_msgs/msg/string.hpp>

#include <vantage/component.hpp>

namespace vantage::demo {

class Talker : public Node {
 public:
  explicit Talker(const NodeOptions& options) : Node("talker", options) {
    ParameterDescriptor message_d;
    message_d.description = "Text of each message, followed by ': <count>'";
    message_ = declare_parameter<std::string>("message", "Hello World", message_d);
    ParameterDescriptor period_d;
    period_d.description = "Seconds between messages";
    period_d.floating_point_range = FloatingPointRange{0.001, 3600.0, 0.0};
    const double period = declare_parameter<double>("period_s", 1.0, period_d);
    publisher_ = create_publisher<std_msgs::msg::String>("chatter", QoS::default_qos());
    timer_ = create_timer(from_seconds(period), [this] { publish(); });
  }

 private:
  void publish() {
    std_msgs::msg::String m;
    m.data(message_ + ": " + std::to_string(++count_));
    logger().info("Publishing: '{}'", m.data());
    publisher_->publish(std::move(m));
  }

  std::string message_;
  std::uint64_t count_ = 0;
  std::shared_ptr<Publisher<std_msgs::msg::String>> publisher_;
  std::shared_ptr<Timer> timer_;
};

}  // namespace vantage::demo

VANTAGE_REGISTER_COMPONENT(vantage::demo::Talker)
