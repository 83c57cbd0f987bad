#pragma once
// Node: a named participant of the graph, with its logger, clock, parameters, publishers,
// subscriptions, timers, services and clients. Components derive from Node (or LifecycleNode)
// and take `const NodeOptions&` in their constructor.

#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/logger.h>

#include <vantage/context.hpp>
#include <vantage/names.hpp>
#include <vantage/parameters.hpp>
#include <vantage/publisher.hpp>
#include <vantage/service.hpp>
#include <vantage/subscription.hpp>
#include <vantage/timer.hpp>

namespace vantage {

class Executor;

struct NodeOptions {
  std::string name;                 ///< replaces the node's default name when not empty
  std::string node_namespace = "/";
  std::shared_ptr<Context> context;  ///< nullptr: Context::default_context()
  /// Sections matching the node's fully qualified name apply, wildcard sections first, then
  /// the specific ones; parameter_overrides win over all of them.
  std::vector<ParameterFile> parameter_files;
  std::vector<ParameterOverride> parameter_overrides;
  std::vector<Remapping> remappings;
  /// Serve ~/get_parameters, ~/set_parameters, ~/list_parameters, ~/describe_parameters.
  bool start_parameter_services = true;
};

class Node {
 public:
  Node(std::string_view default_name, const NodeOptions& options = {});
  virtual ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  const std::string& node_namespace() const { return namespace_; }
  /// "/ns/name".
  const std::string& fully_qualified_name() const { return fqn_; }
  Context& context() const { return *context_; }
  const std::shared_ptr<Context>& context_ptr() const { return context_; }
  spdlog::logger& logger() const { return *logger_; }
  /// System time, or simulated time when the parameter use_sim_time is true.
  Clock& clock() const { return *clock_; }
  Time now() const { return clock_->now(); }

  /// Topic names may be absolute ("/scan"), relative ("scan": in the node's namespace) or
  /// private ("~/debug"); remappings apply. Invalid names throw std::invalid_argument.
  std::string resolve_topic(std::string_view name) const;

  template <Message T>
  std::shared_ptr<Publisher<T>> create_publisher(std::string_view topic,
                                                 const QoS& qos = QoS::default_qos()) {
    return std::make_shared<Publisher<T>>(*this, resolve_topic(topic), qos);
  }

  template <Message T, typename F>
  std::shared_ptr<Subscription<T>> create_subscription(std::string_view topic, const QoS& qos,
                                                       F&& callback) {
    auto sub = std::make_shared<Subscription<T>>(*this, resolve_topic(topic), qos,
                                                 std::forward<F>(callback));
    add_waitable(sub);
    return sub;
  }

  /// A timer on the node clock.
  std::shared_ptr<Timer> create_timer(Duration period, std::function<void()> callback);
  /// A timer on the steady clock, whatever use_sim_time says.
  std::shared_ptr<Timer> create_wall_timer(Duration period, std::function<void()> callback);

  template <Service S>
  std::shared_ptr<ServiceServer<S>> create_service(std::string_view name,
                                                   typename ServiceServer<S>::Callback callback) {
    auto srv = std::make_shared<ServiceServer<S>>(*this, resolve_topic(name), std::move(callback));
    add_waitable(srv);
    return srv;
  }

  template <Service S>
  std::shared_ptr<Client<S>> create_client(std::string_view name) {
    auto client = std::make_shared<Client<S>>(*this, resolve_topic(name));
    add_waitable(client);
    return client;
  }

  /// Declares a parameter (see ParameterStore::declare) and returns its typed value.
  template <typename T>
  T declare_parameter(const std::string& name, const T& default_value,
                      const ParameterDescriptor& descriptor = {}) {
    const ParameterValue v = parameters_.declare(name, ParameterValue(default_value), descriptor);
    if (v.type() != ParameterTraits<T>::kType) return default_value;
    return ParameterTraits<T>::from(v);
  }
  template <typename T>
  T get_parameter(const std::string& name) const {
    const auto v = parameters_.get(name);
    return ParameterTraits<T>::from(*v);
  }
  ParameterStore& parameters() { return parameters_; }
  const ParameterStore& parameters() const { return parameters_; }

  /// A component that finds its configuration unusable says so; a container then refuses to
  /// load it and prints every reason.
  void report_configuration_error(std::string message);
  /// Parameter declaration errors and reported configuration errors.
  std::vector<std::string> configuration_errors() const;

  // Executor interface.
  struct Entities {
    std::vector<std::shared_ptr<detail::Waitable>> waitables;
    std::vector<std::shared_ptr<Timer>> timers;
  };
  /// The live entities (expired ones are pruned).
  Entities entities();
  /// Appends the timers that are due and the waitables that have work.
  void collect_ready(std::vector<std::shared_ptr<detail::Waitable>>& waitables,
                     std::vector<std::shared_ptr<Timer>>& timers);
  std::uint64_t entities_version() const;
  void attach_executor(Executor* executor, WakeSignal* signal);
  void detach_executor(Executor* executor, WakeSignal* signal);
  /// Wakes the executor of this node (something became ready).
  void notify();
  /// A message from another process is ready on `waitable`: run it now if the executor is
  /// idle (see Executor::try_execute_inline), else wake the executor.
  void deliver_from_transport(detail::Waitable& waitable);
  /// Callbacks of one node never run concurrently.
  std::mutex& callback_mutex() { return callback_mutex_; }
  void add_waitable(const std::shared_ptr<detail::Waitable>& waitable);
  void add_timer(const std::shared_ptr<Timer>& timer);

 private:
  void start_parameter_services();

  std::shared_ptr<Context> context_;
  std::string name_;
  std::string namespace_;
  std::string fqn_;
  std::vector<Remapping> remappings_;
  std::shared_ptr<spdlog::logger> logger_;
  ParameterStore parameters_;
  Clock* clock_ = nullptr;
  mutable std::mutex mutex_;
  std::vector<std::weak_ptr<detail::Waitable>> waitables_;
  std::vector<std::weak_ptr<Timer>> timers_;
  std::uint64_t version_ = 0;
  std::atomic<WakeSignal*> signal_{nullptr};
  // Transport threads hold it shared while they deliver inline; detaching waits for them.
  std::shared_mutex executor_mutex_;
  Executor* executor_ = nullptr;
  std::mutex callback_mutex_;
  std::vector<std::string> configuration_errors_;
  std::vector<std::shared_ptr<void>> internal_entities_;  // parameter services
};

}  // namespace vantage
