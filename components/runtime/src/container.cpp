#include <vantage/container.hpp>

#include <algorithm>
#include <set>

#include <composition_interfaces/srv/list_nodes.hpp>
#include <composition_interfaces/srv/load_node.hpp>
#include <composition_interfaces/srv/unload_node.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <vantage/lifecycle_node.hpp>
#include <vantage/parameter_messages.hpp>

namespace vantage {

struct ComponentContainer::Entry {
  std::uint64_t id;
  std::string class_name;
  std::unique_ptr<Node> node;
};

namespace {

std::string join_lines(const std::vector<std::string>& lines) {
  return fmt::format("{}", fmt::join(lines, "\n  "));
}

}  // namespace

ComponentContainer::ComponentContainer(std::string name, std::shared_ptr<Context> context,
                                       Executor& executor, ComponentLoader& loader,
                                       std::vector<ParameterOverride> global_parameters)
    : context_(std::move(context)), executor_(executor), loader_(loader),
      global_parameters_(std::move(global_parameters)) {
  NodeOptions options;
  options.context = context_;
  node_ = std::make_unique<Node>(name, options);
  using composition_interfaces::srv::ListNodes;
  using composition_interfaces::srv::LoadNode;
  using composition_interfaces::srv::UnloadNode;
  auto load_service = node_->create_service<LoadNode>(
      "~/_container/load_node", [this](const LoadNode::Request& req, LoadNode::Response& resp) {
        ComponentSpec spec;
        spec.class_name = req.plugin_name();
        spec.name = req.node_name();
        spec.node_namespace = req.node_namespace().empty() ? "/" : req.node_namespace();
        spec.source = "load request";
        for (const auto& rule : req.remap_rules()) {
          const auto sep = rule.find(":=");
          if (sep == std::string::npos) {
            resp.success(false);
            resp.error_message("remap rule '" + rule + "' is not 'from:=to'");
            return;
          }
          spec.remappings.push_back({rule.substr(0, sep), rule.substr(sep + 2)});
        }
        for (const auto& p : req.parameters()) {
          spec.parameters.push_back({p.name(), from_message(p.value()), "load request"});
        }
        auto loaded = load(spec);
        resp.success(loaded.has_value());
        if (loaded) {
          resp.full_node_name(loaded->fully_qualified_name);
          resp.unique_id(loaded->id);
        } else {
          resp.error_message(loaded.error().message);
        }
      });
  auto unload_service = node_->create_service<UnloadNode>(
      "~/_container/unload_node",
      [this](const UnloadNode::Request& req, UnloadNode::Response& resp) {
        auto r = unload(req.unique_id());
        resp.success(r.has_value());
        if (!r) resp.error_message(r.error().message);
      });
  auto list_service = node_->create_service<ListNodes>(
      "~/_container/list_nodes", [this](const ListNodes::Request&, ListNodes::Response& resp) {
        for (const auto& c : list()) {
          resp.full_node_names().push_back(c.fully_qualified_name);
          resp.unique_ids().push_back(c.id);
        }
      });
  services_ = {load_service, unload_service, list_service};
  executor_.add_node(*node_);
}

ComponentContainer::~ComponentContainer() {
  unload_all();
  executor_.remove_node(*node_);
}

Result<LoadedComponent, ComponentError> ComponentContainer::load(const ComponentSpec& spec) {
  auto factory = loader_.factory(spec.class_name);
  if (!factory) {
    if (spec.source.empty()) return std::unexpected(factory.error());
    return fail(factory.error().code, "{}: {}", spec.source, factory.error().message);
  }

  NodeOptions options;
  options.context = context_;
  options.name = spec.name;
  options.node_namespace = spec.node_namespace;
  options.remappings = spec.remappings;
  // Order matters, later values win: container-wide values, then the sections of the
  // parameter files that match the node's name (known once the node is constructed, when the
  // spec leaves it to the component), then the component's own values. Wildcard values are
  // offered to every node, which need not declare them.
  std::set<std::string> optional_sources;
  if (!global_parameters_.empty()) {
    options.parameter_files.push_back({"container parameters", {{"/**", global_parameters_}}});
  }
  options.parameter_files.insert(options.parameter_files.end(), spec.parameter_files.begin(),
                                 spec.parameter_files.end());
  for (const auto& file : options.parameter_files) {
    for (const auto& section : file.sections) {
      if (section.node_pattern.find('*') == std::string::npos) continue;
      for (const auto& p : section.parameters) optional_sources.insert(p.source);
    }
  }
  options.parameter_overrides = spec.parameters;
  std::unique_ptr<Node> node;
  try {
    node = (*factory)(options);
  } catch (const std::exception& e) {
    return fail(ComponentError::kConstruction, "{}: '{}' failed to start: {}",
                spec.source.empty() ? spec.class_name : spec.source, spec.class_name, e.what());
  }
  std::vector<std::string> problems = node->configuration_errors();
  const auto declared = node->parameters().names();
  for (const auto& unused : node->parameters().unused_overrides()) {
    if (optional_sources.contains(unused.source)) continue;
    problems.push_back(fmt::format("{}: unknown parameter '{}' for node '{}' (it declares: {})",
                                   unused.source, unused.name, node->fully_qualified_name(),
                                   fmt::join(declared, ", ")));
  }
  if (!problems.empty()) {
    return fail(ComponentError::kConfiguration, "'{}' ({}) rejected its configuration:\n  {}",
                node->fully_qualified_name(), spec.class_name, join_lines(problems));
  }
  if (auto* lifecycle = dynamic_cast<LifecycleNode*>(node.get()); lifecycle && spec.autostart) {
    if (auto r = lifecycle->configure(); !r) {
      return fail(ComponentError::kConfiguration, "{}", r.error().message);
    }
    if (auto r = lifecycle->activate(); !r) {
      return fail(ComponentError::kConfiguration, "{}", r.error().message);
    }
  }
  LoadedComponent loaded;
  {
    std::lock_guard lock(mutex_);
    loaded = {next_id_++, spec.class_name, node->fully_qualified_name()};
    entries_.push_back(std::make_unique<Entry>(Entry{loaded.id, spec.class_name, std::move(node)}));
    executor_.add_node(*entries_.back()->node);
  }
  node_->logger().info("loaded {} as {} (id {})", loaded.class_name, loaded.fully_qualified_name,
                       loaded.id);
  return loaded;
}

Result<void, ComponentError> ComponentContainer::unload(std::uint64_t id) {
  std::unique_ptr<Entry> entry;
  {
    std::lock_guard lock(mutex_);
    auto it = std::find_if(entries_.begin(), entries_.end(),
                           [id](const auto& e) { return e->id == id; });
    if (it == entries_.end()) {
      return fail(ComponentError::kNotFound, "no component with id {} in '{}'", id,
                  node_->fully_qualified_name());
    }
    entry = std::move(*it);
    entries_.erase(it);
  }
  executor_.remove_node(*entry->node);
  if (auto* lifecycle = dynamic_cast<LifecycleNode*>(entry->node.get())) {
    if (lifecycle->state() != LifecycleState::kFinalized) (void)lifecycle->shutdown();
  }
  node_->logger().info("unloaded {} (id {})", entry->node->fully_qualified_name(), id);
  entry.reset();
  return {};
}

std::vector<LoadedComponent> ComponentContainer::list() const {
  std::lock_guard lock(mutex_);
  std::vector<LoadedComponent> out;
  for (const auto& e : entries_) out.push_back({e->id, e->class_name, e->node->fully_qualified_name()});
  return out;
}

Node* ComponentContainer::find(std::uint64_t id) const {
  std::lock_guard lock(mutex_);
  for (const auto& e : entries_) {
    if (e->id == id) return e->node.get();
  }
  return nullptr;
}

void ComponentContainer::unload_all() {
  while (true) {
    std::uint64_t id = 0;
    {
      std::lock_guard lock(mutex_);
      if (entries_.empty()) return;
      id = entries_.back()->id;
    }
    (void)unload(id);
  }
}

// ---------------------------------------------------------------------------------------------
namespace {

Result<std::vector<ParameterFile>, ComponentError> load_files(YamlMap& m, const std::string& key,
                                                              const std::filesystem::path& base) {
  std::vector<ParameterFile> files;
  auto names = m.get_or<std::vector<std::string>>(key, {});
  if (!names) return fail_from(ComponentError::kComposition, names.error());
  for (const auto& n : *names) {
    std::filesystem::path p = n;
    if (p.is_relative()) p = base / p;
    auto file = load_parameter_file(p);
    if (!file) {
      return fail(ComponentError::kComposition, "{} (named at {})", file.error().message, m.where(key));
    }
    files.push_back(std::move(*file));
  }
  return files;
}

Result<std::vector<ParameterOverride>, ComponentError> inline_parameters(YamlMap& m,
                                                                         const std::string& key) {
  if (!m.has(key)) return std::vector<ParameterOverride>{};
  auto node = m.node(key);
  if (!node->IsMap()) {
    return fail(ComponentError::kComposition, "{}: must be a map of parameter values", m.where(key));
  }
  YAML::Node wrapper;
  wrapper["/**"]["ros__parameters"] = *node;
  auto file = parse_parameter_file(wrapper, m.file());
  if (!file) return fail_from(ComponentError::kComposition, file.error());
  return file->sections.empty() ? std::vector<ParameterOverride>{} : file->sections.front().parameters;
}

}  // namespace

Result<Composition, ComponentError> load_composition(const std::filesystem::path& path) {
  auto doc = load_yaml_file(path);
  if (!doc) return fail_from(ComponentError::kComposition, doc.error());
  auto top = YamlMap::from(*doc, path.string());
  if (!top) return fail_from(ComponentError::kComposition, top.error());
  const std::filesystem::path base = path.parent_path();
  Composition c;

  if (top->has("container")) {
    auto container = top->map("container");
    if (!container) return fail_from(ComponentError::kComposition, container.error());
    auto name = container->get_or<std::string>("name", c.container_name);
    auto executor = container->get_or<std::string>("executor", c.executor);
    auto threads = container->get_or<int>("threads", 0);
    auto rtf = container->get_or<double>("real_time_factor", 0.0);
    auto duration = container->get_or<double>("duration_s", 0.0);
    for (auto* e : {&name, &executor}) {
      if (!*e) return fail_from(ComponentError::kComposition, e->error());
    }
    if (!threads) return fail_from(ComponentError::kComposition, threads.error());
    if (!rtf) return fail_from(ComponentError::kComposition, rtf.error());
    if (!duration) return fail_from(ComponentError::kComposition, duration.error());
    if (auto done = container->finish(); !done) return fail_from(ComponentError::kComposition, done.error());
    if (*executor != "single_threaded" && *executor != "multi_threaded" && *executor != "simulation") {
      return fail(ComponentError::kComposition,
                  "{}: executor must be single_threaded, multi_threaded or simulation, got '{}'",
                  container->where("executor"), *executor);
    }
    if (*threads < 0 || *threads > 64) {
      return fail(ComponentError::kComposition, "{}: threads must be 0 (one per core) to 64",
                  container->where("threads"));
    }
    if (*rtf < 0 || *duration < 0) {
      return fail(ComponentError::kComposition, "{}: real_time_factor and duration_s must be >= 0",
                  container->where(*rtf < 0 ? "real_time_factor" : "duration_s"));
    }
    c.container_name = *name;
    c.executor = *executor;
    c.threads = *threads;
    c.real_time_factor = *rtf;
    c.duration_s = *duration;
  }

  auto global_files = load_files(*top, "parameter_files", base);
  if (!global_files) return std::unexpected(global_files.error());
  auto global_inline = inline_parameters(*top, "parameters");
  if (!global_inline) return std::unexpected(global_inline.error());
  c.global_parameters = *global_inline;

  auto components = top->node("components");
  if (!components) return fail_from(ComponentError::kComposition, components.error());
  if (!components->IsSequence()) {
    return fail(ComponentError::kComposition, "{}: 'components' must be a list",
                top->where("components"));
  }
  for (const auto& item : *components) {
    auto m = YamlMap::from(item, path.string(), "components[]");
    if (!m) return fail_from(ComponentError::kComposition, m.error());
    ComponentSpec spec;
    spec.source = yaml_location(path.string(), item);
    auto cls = m->get<std::string>("class");
    if (!cls) return fail_from(ComponentError::kComposition, cls.error());
    spec.class_name = *cls;
    auto name = m->get_or<std::string>("name", "");
    auto ns = m->get_or<std::string>("namespace", "/");
    auto autostart = m->get_or<bool>("autostart", true);
    if (!name) return fail_from(ComponentError::kComposition, name.error());
    if (!ns) return fail_from(ComponentError::kComposition, ns.error());
    if (!autostart) return fail_from(ComponentError::kComposition, autostart.error());
    spec.name = *name;
    spec.node_namespace = *ns;
    spec.autostart = *autostart;
    auto params = inline_parameters(*m, "parameters");
    if (!params) return std::unexpected(params.error());
    spec.parameters = *params;
    auto files = load_files(*m, "parameter_files", base);
    if (!files) return std::unexpected(files.error());
    spec.parameter_files = *global_files;
    spec.parameter_files.insert(spec.parameter_files.end(), files->begin(), files->end());
    if (m->has("remappings")) {
      auto remaps = m->map("remappings");
      if (!remaps) return fail_from(ComponentError::kComposition, remaps.error());
      for (const auto& key : remaps->keys()) {
        auto to = remaps->get<std::string>(key);
        if (!to) return fail_from(ComponentError::kComposition, to.error());
        spec.remappings.push_back({key, *to});
      }
    }
    if (auto done = m->finish(); !done) return fail_from(ComponentError::kComposition, done.error());
    c.components.push_back(std::move(spec));
  }
  if (auto done = top->finish(); !done) return fail_from(ComponentError::kComposition, done.error());
  return c;
}

}  // namespace vantage
