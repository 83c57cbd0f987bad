#include <vantage/parameters.hpp>

#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace vantage {

std::string_view to_string(ParameterType type) {
  switch (type) {
    case ParameterType::kNotSet: return "not set";
    case ParameterType::kBool: return "bool";
    case ParameterType::kInteger: return "integer";
    case ParameterType::kDouble: return "double";
    case ParameterType::kString: return "string";
    case ParameterType::kByteArray: return "byte array";
    case ParameterType::kBoolArray: return "bool array";
    case ParameterType::kIntegerArray: return "integer array";
    case ParameterType::kDoubleArray: return "double array";
    case ParameterType::kStringArray: return "string array";
  }
  return "?";
}

std::string ParameterValue::to_string() const {
  return std::visit(
      [](const auto& v) -> std::string {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, std::monostate>) {
          return "null";
        } else if constexpr (std::is_same_v<V, bool>) {
          return v ? "true" : "false";
        } else if constexpr (std::is_same_v<V, std::string>) {
          return "'" + v + "'";
        } else if constexpr (std::is_same_v<V, double>) {
          std::string s = fmt::format("{}", v);
          if (s.find_first_of(".en") == std::string::npos) s += ".0";
          return s;
        } else if constexpr (std::is_same_v<V, std::vector<bool>>) {
          std::vector<std::string> items;
          for (bool b : v) items.push_back(b ? "true" : "false");
          return fmt::format("[{}]", fmt::join(items, ", "));
        } else if constexpr (std::is_same_v<V, std::vector<std::string>>) {
          std::vector<std::string> items;
          for (const auto& s : v) items.push_back("'" + s + "'");
          return fmt::format("[{}]", fmt::join(items, ", "));
        } else if constexpr (std::is_same_v<V, std::vector<double>> ||
                             std::is_same_v<V, std::vector<std::int64_t>> ||
                             std::is_same_v<V, std::vector<std::uint8_t>>) {
          return fmt::format("[{}]", fmt::join(v, ", "));
        } else {
          return fmt::format("{}", v);
        }
      },
      v_);
}

ParameterStore::ParameterStore(std::vector<ParameterOverride> overrides)
    : overrides_(std::move(overrides)), override_used_(overrides_.size(), false) {}

namespace {

// An override of another numeric or empty-array type is converted to the declared type where
// that loses nothing (integers for doubles; an empty list for any array type).
std::optional<ParameterValue> convert(const ParameterValue& value, ParameterType declared) {
  if (value.type() == declared) return value;
  if (declared == ParameterType::kDouble && value.type() == ParameterType::kInteger) {
    return ParameterValue(static_cast<double>(*value.get_if<std::int64_t>()));
  }
  if (declared == ParameterType::kDoubleArray && value.type() == ParameterType::kIntegerArray) {
    std::vector<double> out;
    for (auto i : *value.get_if<std::vector<std::int64_t>>()) out.push_back(static_cast<double>(i));
    return ParameterValue(out);
  }
  const bool empty_array =
      (value.type() == ParameterType::kStringArray && value.get_if<std::vector<std::string>>()->empty()) ||
      (value.type() == ParameterType::kDoubleArray && value.get_if<std::vector<double>>()->empty());
  if (empty_array) {
    switch (declared) {
      case ParameterType::kBoolArray: return ParameterValue(std::vector<bool>{});
      case ParameterType::kIntegerArray: return ParameterValue(std::vector<std::int64_t>{});
      case ParameterType::kDoubleArray: return ParameterValue(std::vector<double>{});
      case ParameterType::kStringArray: return ParameterValue(std::vector<std::string>{});
      case ParameterType::kByteArray: return ParameterValue(std::vector<std::uint8_t>{});
      default: break;
    }
  }
  return std::nullopt;
}

// "a string", "an integer", "an integer array".
std::string with_article(ParameterType type) {
  const std::string name(to_string(type));
  const bool vowel = !name.empty() && std::string_view("aeiou").find(name.front()) != std::string_view::npos;
  return (vowel ? "an " : "a ") + name;
}

}  // namespace

SetParameterResult ParameterStore::check(const std::string& name, const Entry& entry,
                                         const ParameterValue& value) const {
  const ParameterDescriptor& d = entry.descriptor;
  if (value.type() != entry.value.type()) {
    return {false, fmt::format("parameter '{}' is {}, got {} ({})", name,
                               with_article(entry.value.type()), with_article(value.type()),
                               value.to_string())};
  }
  if (d.floating_point_range) {
    const auto& r = *d.floating_point_range;
    const double v = *value.get_if<double>();
    if (!(v >= r.from && v <= r.to)) {
      return {false, fmt::format("parameter '{}' = {} is out of range [{}, {}]", name, v, r.from, r.to)};
    }
    if (r.step > 0 && std::abs(std::remainder(v - r.from, r.step)) > 1e-9 * std::max(1.0, r.step)) {
      return {false, fmt::format("parameter '{}' = {} is not a multiple of {} from {}", name, v,
                                 r.step, r.from)};
    }
  }
  if (d.integer_range) {
    const auto& r = *d.integer_range;
    const std::int64_t v = *value.get_if<std::int64_t>();
    if (v < r.from || v > r.to) {
      return {false, fmt::format("parameter '{}' = {} is out of range [{}, {}]", name, v, r.from, r.to)};
    }
    if (r.step > 0 && (v - r.from) % static_cast<std::int64_t>(r.step) != 0) {
      return {false, fmt::format("parameter '{}' = {} is not a multiple of {} from {}", name, v,
                                 r.step, r.from)};
    }
  }
  return {};
}

ParameterValue ParameterStore::declare(const std::string& name, const ParameterValue& default_value,
                                       const ParameterDescriptor& descriptor) {
  std::lock_guard lock(mutex_);
  Entry entry{default_value, descriptor};
  // The last override of a name wins (files are applied in order, specific after wildcard).
  for (std::size_t i = overrides_.size(); i-- > 0;) {
    if (overrides_[i].name != name) continue;
    for (std::size_t j = 0; j < overrides_.size(); ++j) {
      if (overrides_[j].name == name) override_used_[j] = true;
    }
    const ParameterOverride& o = overrides_[i];
    auto converted = convert(o.value, default_value.type());
    if (!converted) {
      errors_.push_back(fmt::format("{}: parameter '{}' must be a {}, got {} ({})", o.source, name,
                                    to_string(default_value.type()), o.value.to_string(),
                                    to_string(o.value.type())));
      break;
    }
    const SetParameterResult ok = check(name, entry, *converted);
    if (!ok.successful) {
      errors_.push_back(fmt::format("{}: {}", o.source, ok.reason));
      break;
    }
    entry.value = *converted;
    break;
  }
  if (entries_.contains(name)) {
    errors_.push_back(fmt::format("parameter '{}' is declared twice", name));
  }
  entries_[name] = entry;
  return entry.value;
}

bool ParameterStore::has(const std::string& name) const {
  std::lock_guard lock(mutex_);
  return entries_.contains(name);
}

std::optional<ParameterValue> ParameterStore::get(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(name);
  if (it == entries_.end()) return std::nullopt;
  return it->second.value;
}

std::optional<ParameterDescriptor> ParameterStore::describe(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(name);
  if (it == entries_.end()) return std::nullopt;
  return it->second.descriptor;
}

std::vector<std::string> ParameterStore::names() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [name, e] : entries_) out.push_back(name);
  return out;
}

SetParameterResult ParameterStore::set(const std::string& name, const ParameterValue& value) {
  std::vector<std::function<void(const std::string&, const ParameterValue&)>> observers;
  ParameterValue accepted;
  {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(name);
    if (it == entries_.end()) return {false, fmt::format("parameter '{}' is not declared", name)};
    if (it->second.descriptor.read_only) {
      return {false, fmt::format("parameter '{}' is read only", name)};
    }
    auto converted = convert(value, it->second.value.type());
    if (!converted) {
      return {false, fmt::format("parameter '{}' is {}, got {} ({})", name,
                                 with_article(it->second.value.type()), with_article(value.type()),
                                 value.to_string())};
    }
    if (auto ok = check(name, it->second, *converted); !ok.successful) return ok;
    for (const auto& v : validators_) {
      if (auto ok = v(name, *converted); !ok.successful) return ok;
    }
    it->second.value = *converted;
    accepted = *converted;
    observers = observers_;
  }
  for (const auto& o : observers) o(name, accepted);
  return {};
}

void ParameterStore::add_validator(Validator validator) {
  std::lock_guard lock(mutex_);
  validators_.push_back(std::move(validator));
}

void ParameterStore::add_observer(std::function<void(const std::string&, const ParameterValue&)> o) {
  std::lock_guard lock(mutex_);
  observers_.push_back(std::move(o));
}

std::vector<ParameterOverride> ParameterStore::unused_overrides() const {
  std::lock_guard lock(mutex_);
  std::vector<ParameterOverride> out;
  for (std::size_t i = 0; i < overrides_.size(); ++i) {
    if (!override_used_[i]) out.push_back(overrides_[i]);
  }
  return out;
}

std::vector<ParameterOverride> ParameterStore::take_overrides(const std::string& prefix) {
  std::lock_guard lock(mutex_);
  std::vector<ParameterOverride> out;
  for (std::size_t i = 0; i < overrides_.size(); ++i) {
    if (!override_used_[i] && overrides_[i].name.starts_with(prefix)) {
      override_used_[i] = true;
      out.push_back(overrides_[i]);
    }
  }
  return out;
}

std::optional<std::string> ParameterStore::override_source(const std::string& name) const {
  std::lock_guard lock(mutex_);
  for (std::size_t i = overrides_.size(); i-- > 0;) {
    if (overrides_[i].name == name) return overrides_[i].source;
  }
  return std::nullopt;
}

std::vector<std::string> ParameterStore::errors() const {
  std::lock_guard lock(mutex_);
  return errors_;
}

}  // namespace vantage
