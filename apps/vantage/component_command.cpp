// vantage component list|load|unload|types.

#include <cstdio>

#include <vantage/component_loader.hpp>
#include <vantage/graph.hpp>
#include <vantage/parameter_file.hpp>
#include <vantage/parameter_messages.hpp>

#include "cli.hpp"
#include "service_call.hpp"
#include <composition_interfaces/srv/list_nodes.hpp>
#include <composition_interfaces/srv/load_node.hpp>
#include <composition_interfaces/srv/unload_node.hpp>

namespace vantage::cli {

namespace {

constexpr const char* kHelp = R"(usage:
  vantage component types
      component classes available to load (from the plugin indexes on the search path)
  vantage component list [<container>]
      components loaded in every running container (or in one)
  vantage component load <container> <class> [--name NAME] [--namespace NS]
                         [-p key:=value]... [-r from:=to]...
      loads a component into a running container
  vantage component unload <container> <id>
      unloads a component by the id `list` shows

<container> is the container's node name, e.g. /ComponentManager or demo_container.
)";

constexpr std::string_view kListSuffix = "/_container/list_nodes";

std::vector<std::string> containers(CliNode& cli) {
  std::vector<std::string> out;
  for (const auto& s : graph_services(cli.context())) {
    if (s.ends_with(kListSuffix)) out.push_back(s.substr(0, s.size() - kListSuffix.size()));
  }
  return out;
}

int list(const Args& args) {
  CliNode cli("component_list");
  std::vector<std::string> names;
  if (args.positional().size() > 1) {
    names.push_back(absolute_name(args.positional()[1]));
  } else {
    cli.wait_for_discovery(std::chrono::milliseconds(1500));
    names = containers(cli);
  }
  const bool discovered = args.positional().size() <= 1;
  for (const auto& c : names) {
    composition_interfaces::srv::ListNodes::Response resp;
    try {
      resp = call_service<composition_interfaces::srv::ListNodes>(
          cli, c + std::string(kListSuffix), composition_interfaces::srv::ListNodes::Request());
    } catch (const CommandError& e) {
      // A container found on the domain may be shutting down as it is asked: say so, go on.
      if (!discovered) throw;
      std::fprintf(stderr, "%s: skipped: %s\n", c.c_str(), e.what());
      continue;
    }
    std::printf("%s\n", c.c_str());
    for (std::size_t i = 0; i < resp.full_node_names().size(); ++i) {
      std::printf("  %llu  %s\n", static_cast<unsigned long long>(resp.unique_ids()[i]),
                  resp.full_node_names()[i].c_str());
    }
  }
  return 0;
}

int load(const Args& args) {
  const std::string container = absolute_name(args.positional(1, "container name"));
  composition_interfaces::srv::LoadNode::Request req;
  req.package_name("");
  req.plugin_name(args.positional(2, "component class"));
  req.node_name(args.value("--name").value_or(""));
  req.node_namespace(args.value("--namespace").value_or(""));
  for (const auto& r : args.values("-r")) {
    if (r.find(":=") == std::string::npos) throw UsageError("-r takes from:=to, got '" + r + "'");
    req.remap_rules().push_back(r);
  }
  for (const auto& p : args.values("-p")) {
    const auto sep = p.find(":=");
    if (sep == std::string::npos) throw UsageError("-p takes key:=value, got '" + p + "'");
    auto value = parse_parameter_text(p.substr(sep + 2));
    if (!value) throw UsageError("-p " + p + ": " + value.error().message);
    rcl_interfaces::msg::Parameter param;
    param.name(p.substr(0, sep));
    param.value(to_message(*value));
    req.parameters().push_back(param);
  }
  CliNode cli("component_load");
  auto resp = call_service<composition_interfaces::srv::LoadNode>(
      cli, container + "/_container/load_node", req, std::chrono::seconds(20));
  if (!resp.success()) throw CommandError("failed to load component: " + resp.error_message());
  std::printf("Loaded component %llu into '%s' container node as '%s'\n",
              static_cast<unsigned long long>(resp.unique_id()), container.c_str(),
              resp.full_node_name().c_str());
  return 0;
}

int unload(const Args& args) {
  const std::string container = absolute_name(args.positional(1, "container name"));
  const std::string id_text = args.positional(2, "component id");
  char* end = nullptr;
  const unsigned long long id = std::strtoull(id_text.c_str(), &end, 10);
  if (end == id_text.c_str() || *end != '\0') throw UsageError("component id must be a number");
  composition_interfaces::srv::UnloadNode::Request req;
  req.unique_id(id);
  CliNode cli("component_unload");
  auto resp = call_service<composition_interfaces::srv::UnloadNode>(
      cli, container + "/_container/unload_node", req);
  if (!resp.success())
    throw CommandError("failed to unload component " + id_text + ": " + resp.error_message());
  std::printf("Unloaded component %llu from '%s' container node\n", id, container.c_str());
  return 0;
}

int types() {
  ComponentLoader loader;
  for (const auto& t : loader.available()) {
    std::printf("%s  (%s)\n", t.class_name.c_str(),
                t.library.empty() ? "built in" : t.library.filename().c_str());
  }
  return 0;
}

}  // namespace

int component_command(const std::vector<std::string>& argv) {
  Args args(argv, {"--name", "--namespace", "-p", "-r"}, {});
  if (args.help() || args.positional().empty()) {
    std::fputs(kHelp, args.help() ? stdout : stderr);
    return args.help() ? 0 : 2;
  }
  const std::string sub = args.positional()[0];
  if (sub == "list") return list(args);
  if (sub == "load") return load(args);
  if (sub == "unload") return unload(args);
  if (sub == "types") return types();
  throw UsageError("unknown subcommand '" + sub + "'");
}

}  // namespace vantage::cli
