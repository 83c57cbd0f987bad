#pragma once
// Publisher<T>: the same call delivers to subscriptions in this process (by sharing the
// message pointer, no copy, no serialization) and, over Fast DDS, to other processes.

#include <memory>
#include <string>

#include <vantage/detail/entities.hpp>

namespace vantage {

template <Message T>
class Publisher {
 public:
  Publisher(Node& node, std::string topic, const QoS& qos)
      : base_(node, std::move(topic), type_ops<T>(), qos) {}

  /// Zero copy: subscriptions in this process receive this very object.
  void publish(std::shared_ptr<const T> message) { base_.publish(std::move(message)); }
  void publish(std::unique_ptr<T> message) { base_.publish(std::shared_ptr<const T>(std::move(message))); }
  void publish(T&& message) { base_.publish(std::make_shared<const T>(std::move(message))); }
  void publish(const T& message) { base_.publish(std::make_shared<const T>(message)); }

  const std::string& topic() const { return base_.topic(); }
  const QoS& qos() const { return base_.qos(); }
  std::size_t subscription_count() const { return base_.subscription_count(); }
  std::uint64_t published_count() const { return base_.published_count(); }
  std::uint64_t failed_count() const { return base_.failed_count(); }

 private:
  detail::PublisherBase base_;
};

}  // namespace vantage
