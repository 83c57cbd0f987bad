#include <vantage/node.hpp>

#include <algorithm>
#include <stdexcept>

#include <rcl_interfaces/srv/describe_parameters.hpp>
#include <rcl_interfaces/srv/get_parameter_types.hpp>
#include <rcl_interfaces/srv/get_parameters.hpp>
#include <rcl_interfaces/srv/list_parameters.hpp>
#include <rcl_interfaces/srv/set_parameters.hpp>

#include <vantage/executor.hpp>
#include <vantage/logging.hpp>
#include <vantage/parameter_file.hpp>
#include <vantage/parameter_messages.hpp>

namespace vantage {

namespace {

std::string normalize_namespace(std::string ns) {
  if (ns.empty() || ns.front() != '/') ns.insert(ns.begin(), '/');
  while (ns.size() > 1 && ns.back() == '/') ns.pop_back();
  return ns;
}

void validate_node_name(const std::string& name, const std::string& ns) {
  const bool ok = !name.empty() && !std::isdigit(static_cast<unsigned char>(name.front())) &&
                  std::all_of(name.begin(), name.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                  });
  if (!ok) {
    throw std::invalid_argument("'" + name +
                                "' is not a valid node name (letters, digits and '_', not starting "
                                "with a digit)");
  }
  if (ns != "/" && !resolve_topic_name(ns, name, "/")) {
    throw std::invalid_argument("'" + ns + "' is not a valid namespace");
  }
}

// ROS 2 logger names: the node's fully qualified name with dots ("robot.slam").
std::string logger_name(const std::string& fqn) {
  std::string out = fqn.substr(1);
  std::replace(out.begin(), out.end(), '/', '.');
  return out;
}

std::vector<ParameterOverride> initial_values(const NodeOptions& options, std::string_view fqn) {
  std::vector<ParameterOverride> values = parameters_for_node(options.parameter_files, fqn);
  values.insert(values.end(), options.parameter_overrides.begin(),
                options.parameter_overrides.end());
  return values;
}

}  // namespace

Node::Node(std::string_view default_name, const NodeOptions& options)
    : context_(options.context ? options.context : Context::default_context()),
      name_(options.name.empty() ? std::string(default_name) : options.name),
      namespace_(normalize_namespace(options.node_namespace)),
      fqn_(join_name(namespace_, name_)),
      remappings_(options.remappings),
      logger_(make_logger(logger_name(fqn_))),
      parameters_(initial_values(options, fqn_)) {
  validate_node_name(name_, namespace_);
  ParameterDescriptor sim_time;
  sim_time.description = "Read time from /clock (simulated time) instead of the system clock";
  sim_time.read_only = true;
  const bool use_sim_time = declare_parameter<bool>("use_sim_time", false, sim_time);
  clock_ = use_sim_time ? &context_->sim_clock() : &context_->system_clock();
  if (options.start_parameter_services) start_parameter_services();
}

Node::~Node() {
  // A node destroyed while still added to an executor leaves it first, so that the executor
  // never visits freed memory.
  Executor* executor = nullptr;
  {
    std::shared_lock lock(executor_mutex_);
    executor = executor_;
  }
  if (executor != nullptr) executor->remove_node(*this);
  internal_entities_.clear();
}

std::string Node::resolve_topic(std::string_view name) const {
  auto resolved = resolve_topic_name(name, name_, namespace_, remappings_);
  if (!resolved) throw std::invalid_argument(resolved.error().message);
  return *resolved;
}

std::shared_ptr<Timer> Node::create_timer(Duration period, std::function<void()> callback) {
  auto timer = std::make_shared<Timer>(*this, *clock_, period, std::move(callback));
  add_timer(timer);
  return timer;
}

std::shared_ptr<Timer> Node::create_wall_timer(Duration period, std::function<void()> callback) {
  auto timer = std::make_shared<Timer>(*this, context_->steady_clock(), period, std::move(callback));
  add_timer(timer);
  return timer;
}

void Node::report_configuration_error(std::string message) {
  std::lock_guard lock(mutex_);
  configuration_errors_.push_back(std::move(message));
}

std::vector<std::string> Node::configuration_errors() const {
  std::vector<std::string> out = parameters_.errors();
  std::lock_guard lock(mutex_);
  out.insert(out.end(), configuration_errors_.begin(), configuration_errors_.end());
  return out;
}

void Node::add_waitable(const std::shared_ptr<detail::Waitable>& waitable) {
  {
    std::lock_guard lock(mutex_);
    waitables_.push_back(waitable);
    ++version_;
  }
  notify();
}

void Node::add_timer(const std::shared_ptr<Timer>& timer) {
  {
    std::lock_guard lock(mutex_);
    timers_.push_back(timer);
    ++version_;
  }
  notify();
}

Node::Entities Node::entities() {
  Entities out;
  std::lock_guard lock(mutex_);
  std::erase_if(waitables_, [](const auto& w) { return w.expired(); });
  std::erase_if(timers_, [](const auto& w) { return w.expired(); });
  for (const auto& w : waitables_) {
    if (auto s = w.lock()) out.waitables.push_back(std::move(s));
  }
  for (const auto& t : timers_) {
    if (auto s = t.lock()) out.timers.push_back(std::move(s));
  }
  return out;
}

void Node::collect_ready(std::vector<std::shared_ptr<detail::Waitable>>& waitables,
                         std::vector<std::shared_ptr<Timer>>& timers) {
  std::lock_guard lock(mutex_);
  bool expired = false;
  for (const auto& t : timers_) {
    auto s = t.lock();
    if (!s) {
      expired = true;
    } else if (s->is_ready()) {
      timers.push_back(std::move(s));
    }
  }
  for (const auto& w : waitables_) {
    auto s = w.lock();
    if (!s) {
      expired = true;
    } else if (s->has_work()) {
      waitables.push_back(std::move(s));
    }
  }
  if (expired) {
    std::erase_if(waitables_, [](const auto& w) { return w.expired(); });
    std::erase_if(timers_, [](const auto& w) { return w.expired(); });
  }
}

std::uint64_t Node::entities_version() const {
  std::lock_guard lock(mutex_);
  return version_;
}

void Node::attach_executor(Executor* executor, WakeSignal* signal) {
  {
    std::unique_lock lock(executor_mutex_);
    executor_ = executor;
  }
  signal_.store(signal);
  if (clock_->type() == ClockType::kSimulated) clock_->add_listener(signal);
}

void Node::detach_executor(Executor* executor, WakeSignal* signal) {
  WakeSignal* expected = signal;
  signal_.compare_exchange_strong(expected, nullptr);
  {
    std::unique_lock lock(executor_mutex_);
    if (executor_ == executor) executor_ = nullptr;
  }
  if (clock_->type() == ClockType::kSimulated) clock_->remove_listener(signal);
}

void Node::deliver_from_transport(detail::Waitable& waitable) {
  std::shared_lock lock(executor_mutex_);
  if (executor_ == nullptr || !executor_->try_execute_inline(*this, waitable)) notify();
}

void Node::notify() {
  if (WakeSignal* s = signal_.load()) s->notify();
}

void Node::start_parameter_services() {
  using namespace rcl_interfaces::srv;
  auto get = create_service<GetParameters>(
      "~/get_parameters", [this](const GetParameters::Request& req, GetParameters::Response& resp) {
        for (const auto& n : req.names()) {
          auto v = parameters_.get(n);
          resp.values().push_back(to_message(v ? *v : ParameterValue()));
        }
      });
  auto set = create_service<SetParameters>(
      "~/set_parameters", [this](const SetParameters::Request& req, SetParameters::Response& resp) {
        for (const auto& p : req.parameters()) {
          const SetParameterResult r = parameters_.set(p.name(), from_message(p.value()));
          rcl_interfaces::msg::SetParametersResult m;
          m.successful(r.successful);
          m.reason(r.reason);
          resp.results().push_back(m);
          if (r.successful) {
            logger_->info("parameter '{}' set to {}", p.name(), from_message(p.value()).to_string());
          }
        }
      });
  auto list = create_service<ListParameters>(
      "~/list_parameters", [this](const ListParameters::Request& req, ListParameters::Response& resp) {
        for (const auto& n : parameters_.names()) {
          bool match = req.prefixes().empty();
          for (const auto& p : req.prefixes()) match = match || n.rfind(p, 0) == 0;
          if (match) resp.result().names().push_back(n);
        }
      });
  auto describe = create_service<DescribeParameters>(
      "~/describe_parameters",
      [this](const DescribeParameters::Request& req, DescribeParameters::Response& resp) {
        for (const auto& n : req.names()) {
          auto d = parameters_.describe(n);
          auto v = parameters_.get(n);
          resp.descriptors().push_back(
              to_message(n, v ? v->type() : ParameterType::kNotSet, d ? *d : ParameterDescriptor{}));
        }
      });
  auto types = create_service<GetParameterTypes>(
      "~/get_parameter_types",
      [this](const GetParameterTypes::Request& req, GetParameterTypes::Response& resp) {
        for (const auto& n : req.names()) {
          auto v = parameters_.get(n);
          resp.types().push_back(static_cast<std::uint8_t>(v ? v->type() : ParameterType::kNotSet));
        }
      });
  internal_entities_ = {get, set, list, describe, types};
}

}  // namespace vantage
