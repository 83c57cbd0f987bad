#include <vantage/lifecycle_node.hpp>

#include <lifecycle_msgs/msg/transition_event.hpp>
#include <lifecycle_msgs/srv/change_state.hpp>
#include <lifecycle_msgs/srv/get_state.hpp>

namespace vantage {

std::string_view to_string(LifecycleState state) {
  switch (state) {
    case LifecycleState::kUnknown: return "unknown";
    case LifecycleState::kUnconfigured: return "unconfigured";
    case LifecycleState::kInactive: return "inactive";
    case LifecycleState::kActive: return "active";
    case LifecycleState::kFinalized: return "finalized";
    case LifecycleState::kConfiguring: return "configuring";
    case LifecycleState::kCleaningUp: return "cleaningup";
    case LifecycleState::kShuttingDown: return "shuttingdown";
    case LifecycleState::kActivating: return "activating";
    case LifecycleState::kDeactivating: return "deactivating";
    case LifecycleState::kErrorProcessing: return "errorprocessing";
  }
  return "unknown";
}

std::string_view to_string(LifecycleTransition t) {
  switch (t) {
    case LifecycleTransition::kConfigure: return "configure";
    case LifecycleTransition::kCleanup: return "cleanup";
    case LifecycleTransition::kActivate: return "activate";
    case LifecycleTransition::kDeactivate: return "deactivate";
    case LifecycleTransition::kUnconfiguredShutdown: return "unconfigured_shutdown";
    case LifecycleTransition::kInactiveShutdown: return "inactive_shutdown";
    case LifecycleTransition::kActiveShutdown: return "active_shutdown";
  }
  return "unknown";
}

struct LifecycleNode::Services {
  std::shared_ptr<ServiceServer<lifecycle_msgs::srv::ChangeState>> change;
  std::shared_ptr<ServiceServer<lifecycle_msgs::srv::GetState>> get;
  std::shared_ptr<Publisher<lifecycle_msgs::msg::TransitionEvent>> events;
};

LifecycleNode::LifecycleNode(std::string_view default_name, const NodeOptions& options)
    : Node(default_name, options), services_(std::make_unique<Services>()) {
  services_->events =
      create_publisher<lifecycle_msgs::msg::TransitionEvent>("~/transition_event", QoS::default_qos());
  services_->change = create_service<lifecycle_msgs::srv::ChangeState>(
      "~/change_state", [this](const lifecycle_msgs::srv::ChangeState::Request& req,
                               lifecycle_msgs::srv::ChangeState::Response& resp) {
        const auto id = req.transition().id();
        if (id < 1 || id > 7) {
          resp.success(false);
          return;
        }
        resp.success(trigger(static_cast<LifecycleTransition>(id)).has_value());
      });
  services_->get = create_service<lifecycle_msgs::srv::GetState>(
      "~/get_state", [this](const lifecycle_msgs::srv::GetState::Request&,
                            lifecycle_msgs::srv::GetState::Response& resp) {
        const LifecycleState s = state();
        resp.current_state().id(static_cast<std::uint8_t>(s));
        resp.current_state().label(std::string(to_string(s)));
      });
}

LifecycleNode::~LifecycleNode() = default;

LifecycleState LifecycleNode::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

void LifecycleNode::publish_event(LifecycleTransition transition, LifecycleState start,
                                  LifecycleState goal) {
  lifecycle_msgs::msg::TransitionEvent e;
  e.timestamp(static_cast<std::uint64_t>(now().nanoseconds()));
  e.transition().id(static_cast<std::uint8_t>(transition));
  e.transition().label(std::string(to_string(transition)));
  e.start_state().id(static_cast<std::uint8_t>(start));
  e.start_state().label(std::string(to_string(start)));
  e.goal_state().id(static_cast<std::uint8_t>(goal));
  e.goal_state().label(std::string(to_string(goal)));
  services_->events->publish(std::move(e));
}

Result<LifecycleState, LifecycleError> LifecycleNode::trigger(LifecycleTransition transition) {
  std::lock_guard lock(mutex_);
  struct Step {
    LifecycleState from;
    LifecycleState intermediate;
    LifecycleState success;
    CallbackReturn (LifecycleNode::*callback)();
  };
  Step step{};
  using S = LifecycleState;
  switch (transition) {
    case LifecycleTransition::kConfigure:
      step = {S::kUnconfigured, S::kConfiguring, S::kInactive, &LifecycleNode::on_configure};
      break;
    case LifecycleTransition::kCleanup:
      step = {S::kInactive, S::kCleaningUp, S::kUnconfigured, &LifecycleNode::on_cleanup};
      break;
    case LifecycleTransition::kActivate:
      step = {S::kInactive, S::kActivating, S::kActive, &LifecycleNode::on_activate};
      break;
    case LifecycleTransition::kDeactivate:
      step = {S::kActive, S::kDeactivating, S::kInactive, &LifecycleNode::on_deactivate};
      break;
    case LifecycleTransition::kUnconfiguredShutdown:
      step = {S::kUnconfigured, S::kShuttingDown, S::kFinalized, &LifecycleNode::on_shutdown};
      break;
    case LifecycleTransition::kInactiveShutdown:
      step = {S::kInactive, S::kShuttingDown, S::kFinalized, &LifecycleNode::on_shutdown};
      break;
    case LifecycleTransition::kActiveShutdown:
      step = {S::kActive, S::kShuttingDown, S::kFinalized, &LifecycleNode::on_shutdown};
      break;
  }
  if (state_ != step.from) {
    return fail(LifecycleError::kInvalidTransition, "{}: cannot {} from state {}",
                fully_qualified_name(), to_string(transition), to_string(state_));
  }
  const S start = state_;
  state_ = step.intermediate;
  CallbackReturn r;
  try {
    r = (this->*step.callback)();
  } catch (const std::exception& e) {
    logger().error("{} threw: {}", to_string(transition), e.what());
    r = CallbackReturn::kError;
  }
  if (r == CallbackReturn::kSuccess) {
    state_ = step.success;
    publish_event(transition, start, state_);
    logger().info("{} -> {}", to_string(start), to_string(state_));
    return state_;
  }
  if (r == CallbackReturn::kFailure) {
    state_ = start;
    publish_event(transition, start, state_);
    return fail(LifecycleError::kCallbackFailed, "{}: {} failed; staying {}", fully_qualified_name(),
                to_string(transition), to_string(start));
  }
  state_ = S::kErrorProcessing;
  CallbackReturn recovery = CallbackReturn::kError;
  try {
    recovery = on_error();
  } catch (...) {
  }
  state_ = recovery == CallbackReturn::kSuccess ? S::kUnconfigured : S::kFinalized;
  publish_event(transition, start, state_);
  return fail(LifecycleError::kCallbackError, "{}: {} raised an error; now {}",
              fully_qualified_name(), to_string(transition), to_string(state_));
}

Result<LifecycleState, LifecycleError> LifecycleNode::shutdown() {
  switch (state()) {
    case LifecycleState::kUnconfigured: return trigger(LifecycleTransition::kUnconfiguredShutdown);
    case LifecycleState::kInactive: return trigger(LifecycleTransition::kInactiveShutdown);
    case LifecycleState::kActive: return trigger(LifecycleTransition::kActiveShutdown);
    default:
      return fail(LifecycleError::kInvalidTransition, "{}: cannot shut down from state {}",
                  fully_qualified_name(), to_string(state()));
  }
}

}  // namespace vantage
