#pragma once
// Helpers for the mapping component tests: in-process contexts on simulated time, components
// made by class name from the plugin index (as a container would), output folders.

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/component_loader.hpp>
#include <vantage/context.hpp>
#include <vantage/node.hpp>

namespace vantage::mapping::testing {

using Parameters = std::vector<std::pair<std::string, ParameterValue>>;

/// Everything in this process: no DDS.
inline std::shared_ptr<Context> make_context() {
  ContextOptions o;
  o.enable_dds = false;
  return Context::create(o);
}

/// A node on simulated time (driven by a SimulationExecutor), without parameter services.
inline NodeOptions sim_node_options(const std::shared_ptr<Context>& context,
                                    const Parameters& parameters = {}) {
  NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  o.parameter_overrides.push_back({"use_sim_time", true, "test"});
  for (const auto& [name, value] : parameters)
    o.parameter_overrides.push_back({name, value, "test"});
  return o;
}

/// The loader of the plugins in this build tree.
inline ComponentLoader& loader() {
  static ComponentLoader l({std::filesystem::path(VANTAGE_BINARY_DIR) / "lib"});
  return l;
}

/// A component built by class name; nullptr (and a test failure) when its configuration is
/// rejected.
inline std::unique_ptr<Node> make_component(const std::string& class_name,
                                            const std::shared_ptr<Context>& context,
                                            const Parameters& parameters) {
  auto factory = loader().factory(class_name);
  EXPECT_TRUE(factory) << (factory ? "" : factory.error().message);
  if (!factory) return nullptr;
  std::unique_ptr<Node> node = (*factory)(sim_node_options(context, parameters));
  for (const std::string& e : node->configuration_errors()) ADD_FAILURE() << e;
  for (const ParameterOverride& p : node->parameters().unused_overrides()) {
    ADD_FAILURE() << "unknown parameter " << p.name;
  }
  if (!node->configuration_errors().empty()) return nullptr;
  return node;
}

/// An empty folder under the temporary directory.
inline std::filesystem::path fresh_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("vantage_mapping_components_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace vantage::mapping::testing
