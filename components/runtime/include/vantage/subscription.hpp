#pragma once
// Subscription<T>: callbacks run on the executor of the node, with the message shared by every
// subscription of the process (std::shared_ptr<const T>).

#include <functional>
#include <memory>
#include <string>
#include <type_traits>

#include <vantage/detail/entities.hpp>

namespace vantage {

template <Message T>
class Subscription : public detail::SubscriptionBase {
 public:
  /// `callback` takes std::shared_ptr<const T>, const T&, or either plus const MessageInfo&.
  template <typename F>
  Subscription(Node& node, std::string topic, const QoS& qos, F&& callback)
      : detail::SubscriptionBase(node, std::move(topic), type_ops<T>(), qos,
                                 adapt(std::forward<F>(callback))) {}

 private:
  template <typename F>
  static Callback adapt(F&& f) {
    using Fn = std::decay_t<F>;
    return [fn = Fn(std::forward<F>(f))](std::shared_ptr<const void> m, const MessageInfo& info) {
      auto typed = std::static_pointer_cast<const T>(std::move(m));
      if constexpr (std::is_invocable_v<Fn&, std::shared_ptr<const T>, const MessageInfo&>) {
        fn(std::move(typed), info);
      } else if constexpr (std::is_invocable_v<Fn&, const T&, const MessageInfo&>) {
        fn(*typed, info);
      } else if constexpr (std::is_invocable_v<Fn&, std::shared_ptr<const T>>) {
        fn(std::move(typed));
      } else {
        static_assert(std::is_invocable_v<Fn&, const T&>,
                      "subscription callback must take shared_ptr<const T> or const T&");
        fn(*typed);
      }
    };
  }
};

}  // namespace vantage
