#pragma once
// Managed nodes with the ROS 2 lifecycle: unconfigured -> inactive -> active -> finalized.
// Transitions run the on_* callbacks; their state numbers and services (~/change_state,
// ~/get_state) and the ~/transition_event topic are those of lifecycle_msgs.

#include <memory>
#include <mutex>
#include <string>

#include <vantage/node.hpp>

namespace vantage {

/// lifecycle_msgs/State ids.
enum class LifecycleState : std::uint8_t {
  kUnknown = 0, kUnconfigured = 1, kInactive = 2, kActive = 3, kFinalized = 4,
  kConfiguring = 10, kCleaningUp = 11, kShuttingDown = 12, kActivating = 13, kDeactivating = 14,
  kErrorProcessing = 15,
};
/// lifecycle_msgs/Transition ids.
enum class LifecycleTransition : std::uint8_t {
  kConfigure = 1, kCleanup = 2, kActivate = 3, kDeactivate = 4, kUnconfiguredShutdown = 5,
  kInactiveShutdown = 6, kActiveShutdown = 7,
};
enum class CallbackReturn { kSuccess, kFailure, kError };
enum class LifecycleError { kInvalidTransition, kCallbackFailed, kCallbackError };

std::string_view to_string(LifecycleState state);
std::string_view to_string(LifecycleTransition transition);

class LifecycleNode : public Node {
 public:
  LifecycleNode(std::string_view default_name, const NodeOptions& options = {});
  ~LifecycleNode() override;

  LifecycleState state() const;
  /// Runs a transition from the current state. A callback returning kFailure leaves the node
  /// where it was; kError (or an exception) goes through on_error to unconfigured or finalized.
  Result<LifecycleState, LifecycleError> trigger(LifecycleTransition transition);
  Result<LifecycleState, LifecycleError> configure() { return trigger(LifecycleTransition::kConfigure); }
  Result<LifecycleState, LifecycleError> activate() { return trigger(LifecycleTransition::kActivate); }
  Result<LifecycleState, LifecycleError> deactivate() { return trigger(LifecycleTransition::kDeactivate); }
  Result<LifecycleState, LifecycleError> cleanup() { return trigger(LifecycleTransition::kCleanup); }
  /// Finalizes from any primary state.
  Result<LifecycleState, LifecycleError> shutdown();
  bool is_active() const { return state() == LifecycleState::kActive; }

 protected:
  virtual CallbackReturn on_configure() { return CallbackReturn::kSuccess; }
  virtual CallbackReturn on_activate() { return CallbackReturn::kSuccess; }
  virtual CallbackReturn on_deactivate() { return CallbackReturn::kSuccess; }
  virtual CallbackReturn on_cleanup() { return CallbackReturn::kSuccess; }
  virtual CallbackReturn on_shutdown() { return CallbackReturn::kSuccess; }
  /// After a callback error: kSuccess returns to unconfigured, anything else finalizes.
  virtual CallbackReturn on_error() { return CallbackReturn::kSuccess; }

 private:
  struct Services;
  void publish_event(LifecycleTransition transition, LifecycleState start, LifecycleState goal);

  mutable std::recursive_mutex mutex_;
  LifecycleState state_ = LifecycleState::kUnconfigured;
  std::unique_ptr<Services> services_;
};

/// A publisher that only publishes while its lifecycle node is active (others are dropped).
template <Message T>
class LifecyclePublisher {
 public:
  LifecyclePublisher(LifecycleNode& node, std::shared_ptr<Publisher<T>> publisher)
      : node_(node), publisher_(std::move(publisher)) {}
  template <typename M>
  void publish(M&& message) {
    if (node_.is_active()) publisher_->publish(std::forward<M>(message));
  }
  Publisher<T>& publisher() { return *publisher_; }

 private:
  LifecycleNode& node_;
  std::shared_ptr<Publisher<T>> publisher_;
};

}  // namespace vantage
