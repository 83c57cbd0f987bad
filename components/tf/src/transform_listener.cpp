#include "vantage/tf/transform_listener.hpp"

#include <cmath>

#include <fmt/format.h>
#include <spdlog/logger.h>

#include <vantage/convert/geometry.hpp>

namespace vantage::tf {

namespace {

// Senders are not identified by DDS samples; the authority says where the transform came from.
std::string authority_of(const std::string& topic) {
  return "received on " + topic;
}

constexpr std::size_t kMaxWarnKeys = 1024;

bool is_power_of_ten(std::uint64_t n) {
  while (n >= 10 && n % 10 == 0) n /= 10;
  return n == 1;
}

}  // namespace

Result<void, TfError> TransformListenerOptions::validate() const {
  if (tf_topic.empty() && !static_only) {
    return fail(TfError::kInvalidOptions, "tf_topic is empty (and static_only is false)");
  }
  if (tf_static_topic.empty()) return fail(TfError::kInvalidOptions, "tf_static_topic is empty");
  if (!(quaternion_tolerance >= 0.0) || !std::isfinite(quaternion_tolerance)) {
    return fail(TfError::kInvalidOptions,
                "quaternion_tolerance must be finite and not negative, got {}",
                quaternion_tolerance);
  }
  return {};
}

TransformListener::TransformListener(Node& node, TransformBuffer& buffer)
    : TransformListener(node, buffer, TransformListenerOptions{}) {}

Result<std::unique_ptr<TransformListener>, TfError> TransformListener::create(
    Node& node, TransformBuffer& buffer, const TransformListenerOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return std::unique_ptr<TransformListener>(new TransformListener(node, buffer, options));
}

TransformListener::TransformListener(Node& node, TransformBuffer& buffer,
                                     const TransformListenerOptions& options)
    : node_(node), buffer_(buffer), options_(options) {
  if (!options_.static_only) {
    tf_subscription_ = node_.create_subscription<tf2_msgs::msg::TFMessage>(
        options_.tf_topic, dynamic_qos(),
        [this](const tf2_msgs::msg::TFMessage& m) { handle(m, false); });
  }
  tf_static_subscription_ = node_.create_subscription<tf2_msgs::msg::TFMessage>(
      options_.tf_static_topic, static_qos(),
      [this](const tf2_msgs::msg::TFMessage& m) { handle(m, true); });
}

void TransformListener::handle(const tf2_msgs::msg::TFMessage& message, bool is_static) {
  const std::string authority =
      authority_of(is_static ? tf_static_subscription_->topic() : tf_subscription_->topic());
  for (const auto& t : message.transforms()) handle_one(t, is_static, authority);
}

void TransformListener::handle_one(const geometry_msgs::msg::TransformStamped& t, bool is_static,
                                   std::string_view authority) {
  const std::string& parent = t.header().frame_id();
  const std::string& child = t.child_frame_id();
  const Eigen::Vector3d translation = convert::to_eigen(t.transform().translation());
  const Eigen::Quaterniond q = convert::to_eigen(t.transform().rotation());
  const Time stamp = convert::from_msg(t.header().stamp());
  if (!translation.allFinite() || !q.coeffs().allFinite()) {
    ++rejected_;
    warn(child, "nan",
         fmt::format("rejected transform {} -> {} at {}: non-finite translation or rotation",
                     parent, child, stamp.to_string()));
    return;
  }
  const double norm = q.norm();
  if (norm < 1e-9) {
    ++rejected_;
    warn(child, "zero_quaternion",
         fmt::format("rejected transform {} -> {} at {}: zero quaternion", parent, child,
                     stamp.to_string()));
    return;
  }
  const bool off_unit = std::abs(norm - 1.0) > options_.quaternion_tolerance;
  Eigen::Isometry3d parent_T_child = Eigen::Isometry3d::Identity();
  parent_T_child.linear() = q.normalized().toRotationMatrix();
  parent_T_child.translation() = translation;
  auto stored = buffer_.set_transform(parent, child, stamp, parent_T_child, is_static, authority);
  if (!stored) {
    ++rejected_;
    warn(child, to_string(stored.error().code),
         fmt::format("rejected transform: {}", stored.error().message));
    return;
  }
  ++accepted_;
  if (off_unit) {
    ++normalized_;
    warn(child, "normalized",
         fmt::format("transform {} -> {} at {}: quaternion norm {:.6f}, normalised", parent, child,
                     stamp.to_string(), norm));
  }
}

void TransformListener::warn(const std::string& child, std::string_view problem,
                             const std::string& text) {
  std::uint64_t count = 0;
  {
    std::lock_guard lock(warn_mutex_);
    // Bounded even if a sender invents frame names without end.
    if (warn_counts_.size() >= kMaxWarnKeys) warn_counts_.clear();
    count = ++warn_counts_[fmt::format("{}\n{}", child, problem)];
  }
  if (!is_power_of_ten(count)) return;
  if (count == 1) {
    node_.logger().warn("{}", text);
  } else {
    node_.logger().warn("{} ({} times so far)", text, count);
  }
}

}  // namespace vantage::tf
