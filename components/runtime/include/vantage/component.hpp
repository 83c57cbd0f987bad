#pragma once
// Components: node classes compiled into shared libraries (plugins) and loaded by class name.
//
//   class Talker : public vantage::Node {
//    public:
//     explicit Talker(const vantage::NodeOptions& options);
//   };
//   VANTAGE_REGISTER_COMPONENT(vantage::demo::Talker)   // fully qualified, in one .cpp
//
// The CMake function vantage_component_library() builds the library into build/lib and writes
// its index (build/lib/<library>.components: the class names it provides), which loaders read
// to find the library of a class without opening every plugin.

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <vantage/node.hpp>

namespace vantage {

using ComponentFactory = std::function<std::unique_ptr<Node>(const NodeOptions&)>;

class ComponentRegistry {
 public:
  static ComponentRegistry& instance();

  /// Called at load time by VANTAGE_REGISTER_COMPONENT. Returns true.
  bool add(std::string class_name, ComponentFactory factory);
  /// The factory of a class registered so far (builtin or from a loaded library).
  std::optional<ComponentFactory> find(std::string_view class_name) const;
  std::vector<std::string> classes() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, ComponentFactory>> factories_;
};

}  // namespace vantage

#define VANTAGE_COMPONENT_CONCAT_(a, b) a##b
#define VANTAGE_COMPONENT_CONCAT(a, b) VANTAGE_COMPONENT_CONCAT_(a, b)
#define VANTAGE_REGISTER_COMPONENT(ClassName)                                                  \
  namespace {                                                                                  \
  const bool VANTAGE_COMPONENT_CONCAT(vantage_component_registered_, __LINE__) =               \
      ::vantage::ComponentRegistry::instance().add(                                            \
          #ClassName, [](const ::vantage::NodeOptions& options) -> std::unique_ptr<::vantage::Node> { \
            return std::make_unique<ClassName>(options);                                       \
          });                                                                                  \
  }
