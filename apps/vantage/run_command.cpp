// vantage run <composition.yaml>, vantage container <name>.

#include <cstdio>
#include <set>

#include <vantage/container.hpp>
#include <vantage/logging.hpp>

#include "cli.hpp"

namespace vantage::cli {

namespace {

constexpr const char* kRunHelp = R"(usage: vantage run <composition.yaml> [--log-level LEVEL]

Starts a container with the components of a composition file (see config/demo.yaml) and runs
them until Ctrl-C. Any component that cannot be loaded (unknown class, library that fails to
load, rejected parameters) stops the start-up with an error naming the file and line.
)";

constexpr const char* kContainerHelp =
    R"(usage: vantage container <name> [--executor single_threaded|multi_threaded] [--threads N]

Runs an empty component container; load components into it with `vantage component load`.
)";

std::unique_ptr<Executor> make_executor(const Composition& c, const std::shared_ptr<Context>& ctx) {
  if (c.executor == "multi_threaded") {
    return std::make_unique<MultiThreadedExecutor>(static_cast<std::size_t>(c.threads), ctx);
  }
  if (c.executor == "simulation") {
    SimulationOptions o;
    o.real_time_factor = c.real_time_factor;
    o.end_time = from_seconds(c.duration_s);
    return std::make_unique<SimulationExecutor>(o, ctx);
  }
  return std::make_unique<SingleThreadedExecutor>(ctx);
}

void apply_log_level(const Args& args) {
  if (auto level = args.value("--log-level")) {
    const auto l = spdlog::level::from_str(*level);
    if (l == spdlog::level::off && *level != "off") {
      throw UsageError("--log-level takes trace, debug, info, warn or error");
    }
    set_log_level(l);
  }
}

int run_container(Composition composition) {
  auto context = Context::create();
  install_signal_shutdown(context);
  auto executor = make_executor(composition, context);
  ComponentLoader loader;
  ComponentContainer container(composition.container_name, context, *executor, loader,
                               composition.global_parameters);
  for (const auto& spec : composition.components) {
    auto loaded = container.load(spec);
    if (!loaded) throw CommandError(loaded.error().message);
  }
  // A value given for every component must be used by at least one of them.
  std::set<std::string> declared;
  for (const auto& c : container.list()) {
    if (Node* n = container.find(c.id)) {
      for (const auto& name : n->parameters().names()) declared.insert(name);
    }
  }
  for (const auto& p : composition.global_parameters) {
    if (!declared.contains(p.name)) {
      throw CommandError(p.source + ": no component declares parameter '" + p.name + "'");
    }
  }
  for (const auto& spec : composition.components) {
    for (const auto& file : spec.parameter_files) {
      for (const auto& section : file.sections) {
        if (section.node_pattern.find('*') == std::string::npos) continue;
        for (const auto& p : section.parameters) {
          if (!declared.contains(p.name)) {
            throw CommandError(p.source + ": no component declares parameter '" + p.name + "'");
          }
        }
      }
    }
  }
  executor->spin();
  container.unload_all();
  return 0;
}

}  // namespace

int run_command(const std::vector<std::string>& argv) {
  Args args(argv, {"--log-level"}, {});
  if (args.help()) {
    std::fputs(kRunHelp, stdout);
    return 0;
  }
  apply_log_level(args);
  const std::string path = args.positional(0, "composition file");
  auto composition = load_composition(path);
  if (!composition) throw CommandError(composition.error().message);
  return run_container(std::move(*composition));
}

int container_command(const std::vector<std::string>& argv) {
  Args args(argv, {"--executor", "--threads", "--log-level"}, {});
  if (args.help()) {
    std::fputs(kContainerHelp, stdout);
    return 0;
  }
  apply_log_level(args);
  Composition c;
  c.container_name = args.positional(0, "container name");
  if (c.container_name.starts_with("/")) c.container_name.erase(0, 1);
  c.executor = args.value("--executor").value_or("single_threaded");
  if (c.executor != "single_threaded" && c.executor != "multi_threaded") {
    throw UsageError("--executor takes single_threaded or multi_threaded");
  }
  c.threads = static_cast<int>(args.number("--threads", 0));
  return run_container(std::move(c));
}

}  // namespace vantage::cli
