#pragma once
// Binds an options schema (vantage/base/options.hpp) to a node's parameters: every option
// becomes the parameter "<prefix>.<name>" (or "<name>" with an empty prefix), declared with its
// default, range, unit and description, read from the parameter files and the command line,
// range-checked, and then checked as a whole by the schema's cross-field check. Errors are
// reported on the node (Node::report_configuration_error) with their source, so a container
// refuses the component and says why.
//
// With an on_change callback the options stay settable at run time (`vantage param set`,
// ~/set_parameters): a change is checked like a start-up value (type, range, choices, then
// the whole set) and refused with the reason when it fails; accepted, the callback gets the new
// options, on the thread that set the parameter. Without one, and for options marked
// read_only() in the schema, the parameters are read-only.

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include <vantage/base/options.hpp>
#include <vantage/node.hpp>

namespace vantage {

/// Parameter value <-> option value (ParameterValue has no monostate on the options side).
ParameterValue to_parameter_value(const options::Value& value);
std::optional<options::Value> to_option_value(const ParameterValue& value);

/// The options bound to one node under one prefix. The node must outlive it.
class OptionBinding {
 public:
  using OnChange = std::function<void(const options::OptionSet&)>;

  /// Declares and reads every option of `values` (its values are the defaults). Returns nullptr
  /// after reporting the reasons on the node when an override is bad or the set is
  /// inconsistent.
  static std::shared_ptr<OptionBinding> bind(Node& node, std::string prefix,
                                             options::OptionSet values, OnChange on_change = {});

  /// The options as they are now (a copy).
  options::OptionSet values() const;
  const std::string& prefix() const { return prefix_; }
  /// "csqmi.beams" for the option "beams".
  std::string parameter_name(std::string_view option) const;

 private:
  OptionBinding(Node& node, std::string prefix, options::OptionSet values, OnChange on_change);
  /// The option a parameter name stands for (the caller holds mutex_).
  std::optional<options::Field> field_of(const std::string& parameter) const;

  Node& node_;
  std::string prefix_;
  mutable std::mutex mutex_;
  options::OptionSet values_;
  OnChange on_change_;
};

/// Typed options bound to a node (see OptionBinding).
template <typename T>
class BoundOptions {
 public:
  /// The options as they are now (a copy; safe from any thread).
  T get() const { return binding_->values().template as<T>(); }
  const OptionBinding& binding() const { return *binding_; }

 private:
  template <typename U>
  friend std::optional<BoundOptions<U>> bind(Node&, std::string, const options::Schema<U>&,
                                             std::type_identity_t<U>,
                                             std::type_identity_t<std::function<void(const U&)>>);
  explicit BoundOptions(std::shared_ptr<OptionBinding> b) : binding_(std::move(b)) {}
  std::shared_ptr<OptionBinding> binding_;
};

/// Binds `schema` under `prefix` with `defaults` as the default values. nullopt when the
/// configuration is unusable (the reasons are on the node).
template <typename T>
std::optional<BoundOptions<T>> bind(Node& node, std::string prefix,
                                    const options::Schema<T>& schema,
                                    std::type_identity_t<T> defaults = T{},
                                    std::type_identity_t<std::function<void(const T&)>> on_change = {}) {
  OptionBinding::OnChange erased;
  if (on_change) {
    erased = [on_change = std::move(on_change)](const options::OptionSet& s) {
      on_change(s.as<T>());
    };
  }
  auto b = OptionBinding::bind(node, std::move(prefix),
                               options::OptionSet::of(schema, std::move(defaults)),
                               std::move(erased));
  if (!b) return std::nullopt;
  return BoundOptions<T>(std::move(b));
}

}  // namespace vantage
