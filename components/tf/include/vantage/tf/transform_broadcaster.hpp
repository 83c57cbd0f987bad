#pragma once
// Broadcasters of transforms as tf2_msgs/TFMessage.
//
// TransformBroadcaster publishes on /tf (reliable, volatile, keep last 100): the moving frames
// (map -> odom from SLAM, odom -> base_link from the base). StaticTransformBroadcaster publishes
// on /tf_static, latched (reliable, transient local, keep last 1): it keeps every static
// transform sent (one per child frame; a new one for the same child replaces it) and
// republishes the whole set each time, so that a late joiner gets all of them in one message.

#include <memory>
#include <mutex>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include <vantage/base/time.hpp>
#include <vantage/node.hpp>
#include <vantage/qos.hpp>

#include <geometry_msgs/msg/transform_stamped.hpp>
#include <tf2_msgs/msg/tf_message.hpp>

namespace vantage::tf {

class TransformBroadcaster {
 public:
  /// Reliable, volatile, keep last 100 (tf2_ros DynamicBroadcasterQoS).
  static QoS qos() { return QoS{}.reliable().durability_volatile().keep_last(100); }

  explicit TransformBroadcaster(Node& node, std::string_view topic = "/tf");

  void send(const geometry_msgs::msg::TransformStamped& transform);
  /// One TFMessage with all of them.
  void send(const std::vector<geometry_msgs::msg::TransformStamped>& transforms);
  /// parent_T_child at `stamp`.
  void send(std::string_view parent, std::string_view child, Time stamp,
            const Eigen::Isometry3d& parent_T_child);

 private:
  std::shared_ptr<Publisher<tf2_msgs::msg::TFMessage>> publisher_;
};

class StaticTransformBroadcaster {
 public:
  /// Reliable, transient local, keep last 1 (tf2_ros StaticBroadcasterQoS).
  static QoS qos() { return QoS::latched(); }

  explicit StaticTransformBroadcaster(Node& node, std::string_view topic = "/tf_static");

  void send(const geometry_msgs::msg::TransformStamped& transform);
  void send(const std::vector<geometry_msgs::msg::TransformStamped>& transforms);
  void send(std::string_view parent, std::string_view child, Time stamp,
            const Eigen::Isometry3d& parent_T_child);

  /// Every static transform sent so far, in the order their child frames first appeared.
  std::vector<geometry_msgs::msg::TransformStamped> transforms() const;

 private:
  void add_locked(const geometry_msgs::msg::TransformStamped& transform);
  void publish_locked();

  std::shared_ptr<Publisher<tf2_msgs::msg::TFMessage>> publisher_;
  mutable std::mutex mutex_;
  std::vector<geometry_msgs::msg::TransformStamped> transforms_;
};

}  // namespace vantage::tf
