#include <vantage/option_binding.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace vantage {

ParameterValue to_parameter_value(const options::Value& value) {
  return std::visit([](const auto& v) { return ParameterValue(v); }, value);
}

std::optional<options::Value> to_option_value(const ParameterValue& value) {
  return std::visit(
      [](const auto& v) -> std::optional<options::Value> {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_constructible_v<options::Value, V> &&
                      !std::is_same_v<V, std::monostate> &&
                      !std::is_same_v<V, std::vector<bool>> &&
                      !std::is_same_v<V, std::vector<std::uint8_t>>) {
          return options::Value(v);
        } else {
          return std::nullopt;
        }
      },
      value.storage());
}

OptionBinding::OptionBinding(Node& node, std::string prefix, options::OptionSet values,
                             OnChange on_change)
    : node_(node),
      prefix_(std::move(prefix)),
      values_(std::move(values)),
      on_change_(std::move(on_change)) {}

std::string OptionBinding::parameter_name(std::string_view option) const {
  return prefix_.empty() ? std::string(option) : fmt::format("{}.{}", prefix_, option);
}

std::optional<options::Field> OptionBinding::field_of(const std::string& parameter) const {
  std::string_view name = parameter;
  if (!prefix_.empty()) {
    if (!name.starts_with(prefix_) || name.size() <= prefix_.size() ||
        name[prefix_.size()] != '.') {
      return std::nullopt;
    }
    name.remove_prefix(prefix_.size() + 1);
  }
  const options::Field* f = values_.find(name);
  if (f == nullptr) return std::nullopt;
  return *f;
}

options::OptionSet OptionBinding::values() const {
  const std::lock_guard lock(mutex_);
  return values_.clone();
}

std::shared_ptr<OptionBinding> OptionBinding::bind(Node& node, std::string prefix,
                                                   options::OptionSet values,
                                                   OnChange on_change) {
  std::shared_ptr<OptionBinding> b(
      new OptionBinding(node, std::move(prefix), std::move(values), std::move(on_change)));
  ParameterStore& store = node.parameters();
  const std::size_t errors_before = store.errors().size();
  bool ok = true;
  for (const options::Field& f : b->values_.fields()) {
    const std::string name = b->parameter_name(f.name);
    ParameterDescriptor d;
    d.description = f.full_description();
    d.read_only = f.read_only || !b->on_change_;
    if (f.real_range) d.floating_point_range = FloatingPointRange{f.real_range->min, f.real_range->max, 0.0};
    if (f.integer_range) d.integer_range = IntegerRange{f.integer_range->min, f.integer_range->max, 0};
    if (!f.choices.empty()) d.additional_constraints = fmt::format("one of: {}", fmt::join(f.choices, ", "));
    const ParameterValue value = store.declare(name, to_parameter_value(b->values_.get(f)), d);
    const auto option = to_option_value(value);
    std::optional<std::string> error =
        option ? b->values_.set(f, *option)
               : std::optional<std::string>(fmt::format("{}: unsupported type", f.name));
    if (error) {
      const auto source = store.override_source(name);
      node.report_configuration_error(fmt::format("{}parameter '{}': {}",
                                                  source ? *source + ": " : "", name, *error));
      ok = false;
    }
  }
  if (store.errors().size() != errors_before) ok = false;
  if (ok) {
    if (auto e = b->values_.check()) {
      node.report_configuration_error(
          fmt::format("parameters {}: {}", b->prefix_.empty() ? "of " + node.name() : b->prefix_ + ".*", *e));
      ok = false;
    }
  }
  if (!ok) return nullptr;
  if (!b->on_change_) return b;

  // A change is tried on a copy first: only a set that stays consistent is accepted.
  std::weak_ptr<OptionBinding> weak = b;
  store.add_validator([weak](const std::string& name, const ParameterValue& value) -> SetParameterResult {
    auto self = weak.lock();
    if (!self) return {};
    const std::lock_guard lock(self->mutex_);
    const auto f = self->field_of(name);
    if (!f) return {};
    const auto option = to_option_value(value);
    if (!option) return {false, fmt::format("parameter '{}': unsupported type", name)};
    options::OptionSet candidate = self->values_.clone();
    if (auto e = candidate.set(*f, *option)) return {false, fmt::format("parameter '{}': {}", name, *e)};
    if (auto e = candidate.check()) return {false, fmt::format("parameter '{}': {}", name, *e)};
    return {};
  });
  store.add_observer([weak](const std::string& name, const ParameterValue& value) {
    auto self = weak.lock();
    if (!self) return;
    options::OptionSet now;
    {
      const std::lock_guard lock(self->mutex_);
      const auto f = self->field_of(name);
      if (!f) return;
      const auto option = to_option_value(value);
      if (!option) return;
      if (self->values_.set(*f, *option)) return;
      now = self->values_.clone();
    }
    self->on_change_(now);
  });
  return b;
}

}  // namespace vantage
