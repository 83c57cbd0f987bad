// vantage param list|get|set.

#include <cstdio>

#include <vantage/parameter_file.hpp>
#include <vantage/parameter_messages.hpp>

#include "cli.hpp"
#include "service_call.hpp"
#include <rcl_interfaces/srv/get_parameters.hpp>
#include <rcl_interfaces/srv/list_parameters.hpp>
#include <rcl_interfaces/srv/set_parameters.hpp>

namespace vantage::cli {

namespace {

constexpr const char* kHelp = R"(usage:
  vantage param list <node>
  vantage param get <node> <name>
  vantage param set <node> <name> <value>      (value as YAML: 3, 2.5, true, text, [1, 2])

<node> is the node's name, e.g. /talker or /robot/slam.
)";

std::string describe(const ParameterValue& v) {
  switch (v.type()) {
    case ParameterType::kNotSet:
      return "Parameter not set";
    case ParameterType::kBool:
      return std::string("Boolean value is: ") + (*v.get_if<bool>() ? "True" : "False");
    case ParameterType::kInteger:
      return "Integer value is: " + v.to_string();
    case ParameterType::kDouble:
      return "Double value is: " + v.to_string();
    case ParameterType::kString:
      return "String value is: " + *v.get_if<std::string>();
    default:
      return std::string(to_string(v.type())) + " value is: " + v.to_string();
  }
}

}  // namespace

int param_command(const std::vector<std::string>& argv) {
  Args args(argv, {}, {});
  if (args.help() || args.positional().empty()) {
    std::fputs(kHelp, args.help() ? stdout : stderr);
    return args.help() ? 0 : 2;
  }
  const std::string sub = args.positional()[0];
  const std::string node = absolute_name(args.positional(1, "node name"));
  CliNode cli("param");
  if (sub == "list") {
    auto resp = call_service<rcl_interfaces::srv::ListParameters>(
        cli, node + "/list_parameters", rcl_interfaces::srv::ListParameters::Request());
    for (const auto& n : resp.result().names()) std::printf("  %s\n", n.c_str());
    return 0;
  }
  if (sub == "get") {
    rcl_interfaces::srv::GetParameters::Request req;
    req.names().push_back(args.positional(2, "parameter name"));
    auto resp =
        call_service<rcl_interfaces::srv::GetParameters>(cli, node + "/get_parameters", req);
    if (resp.values().empty()) throw CommandError("no answer for the parameter");
    const ParameterValue v = from_message(resp.values().front());
    std::printf("%s\n", describe(v).c_str());
    return v.type() == ParameterType::kNotSet ? 1 : 0;
  }
  if (sub == "set") {
    const std::string name = args.positional(2, "parameter name");
    auto value = parse_parameter_text(args.positional(3, "value"));
    if (!value) throw UsageError(value.error().message);
    rcl_interfaces::srv::SetParameters::Request req;
    rcl_interfaces::msg::Parameter p;
    p.name(name);
    p.value(to_message(*value));
    req.parameters().push_back(p);
    auto resp =
        call_service<rcl_interfaces::srv::SetParameters>(cli, node + "/set_parameters", req);
    if (resp.results().empty() || !resp.results().front().successful()) {
      throw CommandError("Setting parameter failed: " + (resp.results().empty()
                                                             ? std::string("no answer")
                                                             : resp.results().front().reason()));
    }
    std::printf("Set parameter successful\n");
    return 0;
  }
  throw UsageError("unknown subcommand '" + sub + "'");
}

}  // namespace vantage::cli
