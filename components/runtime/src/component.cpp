#include <vantage/component.hpp>

#include <algorithm>

namespace vantage {

ComponentRegistry& ComponentRegistry::instance() {
  static ComponentRegistry registry;
  return registry;
}

bool ComponentRegistry::add(std::string class_name, ComponentFactory factory) {
  std::lock_guard lock(mutex_);
  for (auto& [name, f] : factories_) {
    if (name == class_name) {
      f = std::move(factory);
      return true;
    }
  }
  factories_.emplace_back(std::move(class_name), std::move(factory));
  return true;
}

std::optional<ComponentFactory> ComponentRegistry::find(std::string_view class_name) const {
  std::lock_guard lock(mutex_);
  for (const auto& [name, f] : factories_) {
    if (name == class_name) return f;
  }
  return std::nullopt;
}

std::vector<std::string> ComponentRegistry::classes() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [name, f] : factories_) out.push_back(name);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace vantage
