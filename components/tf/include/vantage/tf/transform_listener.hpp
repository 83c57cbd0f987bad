#pragma once
// TransformListener: feeds a TransformBuffer from /tf and /tf_static (tf2_msgs/TFMessage).
// Its subscriptions belong to the given node and run on that node's executor.
//
// Each TransformStamped becomes buffer.set_transform(header.frame_id, child_frame_id,
// header.stamp, transform). Non-finite values and zero quaternions are rejected; a quaternion
// whose norm is off by more than quaternion_tolerance is normalised with a warning (inside the
// tolerance it is normalised silently); transforms the buffer refuses (second parent, loop, old
// data ...) are counted. Warnings name the frames and are logged on the 1st, 10th, 100th ...
// occurrence of each (child frame, problem) so that a 50 Hz fault does not flood the log.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <vantage/base/result.hpp>
#include <vantage/node.hpp>
#include <vantage/qos.hpp>
#include <vantage/tf/transform_buffer.hpp>

#include <tf2_msgs/msg/tf_message.hpp>

namespace vantage::tf {

struct TransformListenerOptions {
  std::string tf_topic = "/tf";
  std::string tf_static_topic = "/tf_static";
  /// Subscribe to the static topic only (for a node that needs only the fixed sensor frames).
  bool static_only = false;
  /// Largest | |q| - 1 | accepted without a warning before normalising.
  double quaternion_tolerance = 1e-3;

  Result<void, TfError> validate() const;
};

class TransformListener {
 public:
  /// Reliable, volatile, keep last 100 (tf2_ros DynamicListenerQoS).
  static QoS dynamic_qos() { return QoS{}.reliable().durability_volatile().keep_last(100); }
  /// Reliable, transient local, keep last 100 (tf2_ros StaticListenerQoS): a late joiner gets
  /// the static transforms every broadcaster has latched.
  static QoS static_qos() { return QoS{}.reliable().transient_local().keep_last(100); }

  /// A listener with the default options. `node` and `buffer` must outlive it.
  TransformListener(Node& node, TransformBuffer& buffer);
  static Result<std::unique_ptr<TransformListener>, TfError> create(
      Node& node, TransformBuffer& buffer, const TransformListenerOptions& options);
  TransformListener(const TransformListener&) = delete;
  TransformListener& operator=(const TransformListener&) = delete;

  /// Transforms stored in the buffer.
  std::uint64_t accepted_count() const { return accepted_.load(); }
  /// Transforms dropped (malformed, or refused by the buffer).
  std::uint64_t rejected_count() const { return rejected_.load(); }
  /// Accepted transforms whose quaternion was off by more than the tolerance.
  std::uint64_t normalized_count() const { return normalized_.load(); }

 private:
  TransformListener(Node& node, TransformBuffer& buffer, const TransformListenerOptions& options);
  void handle(const tf2_msgs::msg::TFMessage& message, bool is_static);
  void handle_one(const geometry_msgs::msg::TransformStamped& t, bool is_static,
                  std::string_view authority);
  void warn(const std::string& child, std::string_view problem, const std::string& text);

  Node& node_;
  TransformBuffer& buffer_;
  TransformListenerOptions options_;
  std::shared_ptr<Subscription<tf2_msgs::msg::TFMessage>> tf_subscription_;
  std::shared_ptr<Subscription<tf2_msgs::msg::TFMessage>> tf_static_subscription_;
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> normalized_{0};
  std::mutex warn_mutex_;
  std::map<std::string, std::uint64_t, std::less<>> warn_counts_;
};

}  // namespace vantage::tf
