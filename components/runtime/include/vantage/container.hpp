#pragma once
// A component container: a node (default name "ComponentManager") that loads components into
// its executor, from a composition file or at run time on request over DDS — the
// composition_interfaces services ~/_container/load_node, ~/_container/unload_node and
// ~/_container/list_nodes of ROS 2, so `ros2 component load` works against it too.

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <vantage/component_loader.hpp>
#include <vantage/executor.hpp>
#include <vantage/node.hpp>
#include <vantage/parameter_file.hpp>

namespace vantage {

/// What to load: a class, the node's name and namespace, parameters and remappings.
struct ComponentSpec {
  std::string class_name;
  std::string name;                  ///< empty: the component's default name
  std::string node_namespace = "/";
  std::vector<ParameterOverride> parameters;      ///< this node's own values (win over files)
  std::vector<ParameterFile> parameter_files;     ///< ROS 2 parameter files (sections by node)
  std::vector<Remapping> remappings;
  bool autostart = true;             ///< configure and activate lifecycle components
  std::string source;                ///< where the spec came from, for messages
};

struct LoadedComponent {
  std::uint64_t id;
  std::string class_name;
  std::string fully_qualified_name;
};

class ComponentContainer {
 public:
  ComponentContainer(std::string name, std::shared_ptr<Context> context, Executor& executor,
                     ComponentLoader& loader, std::vector<ParameterOverride> global_parameters = {});
  ~ComponentContainer();

  /// Loads a component into the executor. Unknown parameters (for this node), wrong types,
  /// out-of-range values and configuration errors reported by the component fail the load.
  Result<LoadedComponent, ComponentError> load(const ComponentSpec& spec);
  Result<void, ComponentError> unload(std::uint64_t id);
  std::vector<LoadedComponent> list() const;
  /// Unloads everything (in reverse load order).
  void unload_all();
  Node& node() { return *node_; }
  Node* find(std::uint64_t id) const;

 private:
  struct Entry;
  std::shared_ptr<Context> context_;
  Executor& executor_;
  ComponentLoader& loader_;
  std::vector<ParameterOverride> global_parameters_;
  std::unique_ptr<Node> node_;
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<Entry>> entries_;
  std::uint64_t next_id_ = 1;
  std::vector<std::shared_ptr<void>> services_;
};

/// A composition file: the container and its components.
///
///   container: {name: robot, executor: multi_threaded, threads: 2}
///   parameter_files: [robot_params.yaml]        # ROS 2 parameter files, for every component
///   parameters: {use_sim_time: true}            # for every component
///   components:
///     - class: vantage::demo::Talker
///       name: talker
///       namespace: /
///       parameters: {message: Hello}
///       parameter_files: [talker.yaml]
///       remappings: {chatter: /chatter}
///
/// Relative paths are relative to the composition file. executor: single_threaded (default),
/// multi_threaded (threads), simulation (real_time_factor, duration_s).
struct Composition {
  std::string container_name = "ComponentManager";
  std::string executor = "single_threaded";
  int threads = 0;
  double real_time_factor = 0.0;
  double duration_s = 0.0;
  std::vector<ParameterOverride> global_parameters;
  std::vector<ComponentSpec> components;
};

Result<Composition, ComponentError> load_composition(const std::filesystem::path& path);

}  // namespace vantage
