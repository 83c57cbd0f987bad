// Components for the framework's behaviour tests, loaded as a plugin (tests/plugins) by
// containers in the test process and in `vantage run` / `vantage container` subprocesses.

#include <stdexcept>

#include <vantage/component.hpp>
#include <vantage/lifecycle_node.hpp>

#include <std_msgs/msg/int32.hpp>
#include <std_msgs/msg/string.hpp>

namespace vantage::behaviour {

/// Parameters of every kind: ranged integer and double, nested key, read-only, arrays, a
/// validator and a consistency check reported as a configuration error.
class Configurable : public Node {
 public:
  explicit Configurable(const NodeOptions& options) : Node("configurable", options) {
    ParameterDescriptor count_d;
    count_d.description = "An integer in [0, 10]";
    count_d.integer_range = IntegerRange{0, 10, 0};
    declare_parameter<std::int64_t>("count", 3, count_d);
    ParameterDescriptor gain_d;
    gain_d.description = "A double in [0, 1]";
    gain_d.floating_point_range = FloatingPointRange{0.0, 1.0, 0.0};
    declare_parameter<double>("gain", 0.5, gain_d);
    ParameterDescriptor range_d;
    range_d.description = "Metres, nested key";
    range_d.floating_point_range = FloatingPointRange{0.1, 100.0, 0.0};
    declare_parameter<double>("laser.max_range", 30.0, range_d);
    declare_parameter<std::string>("label", "plain");
    ParameterDescriptor frame_d;
    frame_d.description = "Fixed at start-up";
    frame_d.read_only = true;
    declare_parameter<std::string>("frame", "base_link", frame_d);
    declare_parameter<bool>("enabled", true);
    declare_parameter<std::vector<double>>("weights", {1.0, 2.0});
    const auto low = declare_parameter<std::int64_t>("low", 0);
    const auto high = declare_parameter<std::int64_t>("high", 100);
    if (low > high) {
      report_configuration_error("low (" + std::to_string(low) + ") must not exceed high (" +
                                 std::to_string(high) + ")");
    }
    parameters().add_validator([](const std::string& name, const ParameterValue& value) {
      const auto* text = value.get_if<std::string>();
      if (name == "label" && text != nullptr && *text == "forbidden") {
        return SetParameterResult{false, "label 'forbidden' is not allowed"};
      }
      return SetParameterResult{};
    });
  }
};

/// Publishes its tick count on `ticks` and then throws, every `period_s`.
class ThrowingTimer : public Node {
 public:
  explicit ThrowingTimer(const NodeOptions& options) : Node("throwing_timer", options) {
    const double period = declare_parameter<double>("period_s", 0.02);
    publisher_ = create_publisher<std_msgs::msg::Int32>("ticks");
    timer_ = create_timer(from_seconds(period), [this] {
      std_msgs::msg::Int32 m;
      m.data(++ticks_);
      publisher_->publish(m);
      throw std::runtime_error("deliberate failure in timer tick " + std::to_string(ticks_));
    });
  }

 private:
  std::int32_t ticks_ = 0;
  std::shared_ptr<Publisher<std_msgs::msg::Int32>> publisher_;
  std::shared_ptr<Timer> timer_;
};

/// Throws from its subscription callback on every message of `input`: a std::exception, or an
/// int when the message is "int". Before throwing it echoes the message on `seen`.
class ThrowingSubscriber : public Node {
 public:
  explicit ThrowingSubscriber(const NodeOptions& options) : Node("throwing_subscriber", options) {
    publisher_ = create_publisher<std_msgs::msg::String>("seen");
    subscription_ = create_subscription<std_msgs::msg::String>(
        "input", QoS::default_qos(), [this](const std_msgs::msg::String& m) {
          publisher_->publish(m);
          if (m.data() == "int") throw 42;
          throw std::runtime_error("deliberate failure on message '" + m.data() + "'");
        });
  }

 private:
  std::shared_ptr<Publisher<std_msgs::msg::String>> publisher_;
  std::shared_ptr<Subscription<std_msgs::msg::String>> subscription_;
};

/// Cannot be constructed.
class ThrowingConstructor : public Node {
 public:
  explicit ThrowingConstructor(const NodeOptions& options) : Node("throwing_constructor", options) {
    throw std::runtime_error("deliberate constructor failure");
  }
};

/// A managed talker: publishes "<count>" on `chatter` every `period_s`, only while active.
class ManagedTalker : public LifecycleNode {
 public:
  explicit ManagedTalker(const NodeOptions& options) : LifecycleNode("managed_talker", options) {
    period_ = declare_parameter<double>("period_s", 0.02);
  }

 protected:
  CallbackReturn on_configure() override {
    publisher_ = std::make_unique<LifecyclePublisher<std_msgs::msg::String>>(
        *this, create_publisher<std_msgs::msg::String>("chatter"));
    timer_ = create_timer(from_seconds(period_), [this] {
      std_msgs::msg::String m;
      m.data(std::to_string(++count_));
      publisher_->publish(m);
    });
    return CallbackReturn::kSuccess;
  }
  CallbackReturn on_cleanup() override {
    timer_.reset();
    publisher_.reset();
    return CallbackReturn::kSuccess;
  }

 private:
  double period_ = 0.02;
  std::uint64_t count_ = 0;
  std::unique_ptr<LifecyclePublisher<std_msgs::msg::String>> publisher_;
  std::shared_ptr<Timer> timer_;
};

}  // namespace vantage::behaviour

VANTAGE_REGISTER_COMPONENT(vantage::behaviour::Configurable)
VANTAGE_REGISTER_COMPONENT(vantage::behaviour::ThrowingTimer)
VANTAGE_REGISTER_COMPONENT(vantage::behaviour::ThrowingSubscriber)
VANTAGE_REGISTER_COMPONENT(vantage::behaviour::ThrowingConstructor)
VANTAGE_REGISTER_COMPONENT(vantage::behaviour::ManagedTalker)
