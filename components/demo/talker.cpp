// Publishes std_msgs/String "<message>: <count>" on `chatter` every `period_s` seconds. Both
// parameters can be changed while it runs (`vantage param set /talker period_s 0.5`).

#include <mutex>

#include <std_msgs/msg/string.hpp>

#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/option_binding.hpp>

namespace vantage::demo {

struct TalkerOptions {
  std::string message = "Hello World";
  double period_s = 1.0;

  static const options::Schema<TalkerOptions>& schema() {
    static const options::Schema<TalkerOptions> s = [] {
      options::Schema<TalkerOptions> o;
      o.add("message", &TalkerOptions::message, "Text of each message, followed by ': <count>'")
          .add("period_s", &TalkerOptions::period_s, {0.001, 3600.0}, "s",
               "Time between messages");
      return o;
    }();
    return s;
  }
};

class Talker : public Node {
 public:
  explicit Talker(const NodeOptions& options) : Node("talker", options) {
    auto bound = bind(*this, "", TalkerOptions::schema(), TalkerOptions{},
                      [this](const TalkerOptions& o) { apply(o); });
    if (!bound) return;
    options_ = bound->get();
    publisher_ = create_publisher<std_msgs::msg::String>("chatter", QoS::default_qos());
    timer_ = create_timer(from_seconds(options_.period_s), [this] { publish(); });
    bound_ = std::move(bound);
  }

 private:
  void apply(const TalkerOptions& o) {
    const std::lock_guard lock(mutex_);
    if (o.period_s != options_.period_s) {
      timer_ = create_timer(from_seconds(o.period_s), [this] { publish(); });
    }
    options_ = o;
  }

  void publish() {
    std_msgs::msg::String m;
    {
      const std::lock_guard lock(mutex_);
      m.data(options_.message + ": " + std::to_string(++count_));
    }
    logger().info("Publishing: '{}'", m.data());
    publisher_->publish(std::move(m));
  }

  std::mutex mutex_;
  TalkerOptions options_;
  std::optional<BoundOptions<TalkerOptions>> bound_;
  std::uint64_t count_ = 0;
  std::shared_ptr<Publisher<std_msgs::msg::String>> publisher_;
  std::shared_ptr<Timer> timer_;
};

}  // namespace vantage::demo

VANTAGE_REGISTER_COMPONENT(vantage::demo::Talker)
