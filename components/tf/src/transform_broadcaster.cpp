#include "vantage/tf/transform_broadcaster.hpp"

#include <vantage/convert/geometry.hpp>

namespace vantage::tf {

TransformBroadcaster::TransformBroadcaster(Node& node, std::string_view topic)
    : publisher_(node.create_publisher<tf2_msgs::msg::TFMessage>(topic, qos())) {}

void TransformBroadcaster::send(const geometry_msgs::msg::TransformStamped& transform) {
  send(std::vector<geometry_msgs::msg::TransformStamped>{transform});
}

void TransformBroadcaster::send(
    const std::vector<geometry_msgs::msg::TransformStamped>& transforms) {
  auto message = std::make_unique<tf2_msgs::msg::TFMessage>();
  message->transforms(transforms);
  publisher_->publish(std::move(message));
}

void TransformBroadcaster::send(std::string_view parent, std::string_view child, Time stamp,
                                const Eigen::Isometry3d& parent_T_child) {
  send(convert::make_transform_stamped(parent, child, stamp, parent_T_child));
}

StaticTransformBroadcaster::StaticTransformBroadcaster(Node& node, std::string_view topic)
    : publisher_(node.create_publisher<tf2_msgs::msg::TFMessage>(topic, qos())) {}

void StaticTransformBroadcaster::send(const geometry_msgs::msg::TransformStamped& transform) {
  std::lock_guard lock(mutex_);
  add_locked(transform);
  publish_locked();
}

void StaticTransformBroadcaster::send(
    const std::vector<geometry_msgs::msg::TransformStamped>& transforms) {
  std::lock_guard lock(mutex_);
  for (const auto& t : transforms) add_locked(t);
  publish_locked();
}

void StaticTransformBroadcaster::send(std::string_view parent, std::string_view child, Time stamp,
                                      const Eigen::Isometry3d& parent_T_child) {
  send(convert::make_transform_stamped(parent, child, stamp, parent_T_child));
}

std::vector<geometry_msgs::msg::TransformStamped> StaticTransformBroadcaster::transforms() const {
  std::lock_guard lock(mutex_);
  return transforms_;
}

void StaticTransformBroadcaster::add_locked(const geometry_msgs::msg::TransformStamped& transform) {
  for (auto& kept : transforms_) {
    if (kept.child_frame_id() == transform.child_frame_id()) {
      kept = transform;
      return;
    }
  }
  transforms_.push_back(transform);
}

void StaticTransformBroadcaster::publish_locked() {
  auto message = std::make_unique<tf2_msgs::msg::TFMessage>();
  message->transforms(transforms_);
  publisher_->publish(std::move(message));
}

}  // namespace vantage::tf
