#pragma once
// ROS 2 parameter files:
//
//   /robot:                 # optional namespace levels
//     slam:                 # node name ("/robot/slam"); "/**" matches every node, "*" one
//                           # name level; a name without namespace matches it in any namespace
//       ros__parameters:
//         particles: 30
//         laser: {max_range: 30.0}   # nested maps give dotted names: laser.max_range
//
// Values keep the file and line they came from, so a wrong type, a value out of range or a
// key no node declares is reported as "file:line: ...".

#include <filesystem>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <vantage/base/yaml_reader.hpp>
#include <vantage/parameters.hpp>

namespace vantage {

ConfigResult<ParameterFile> load_parameter_file(const std::filesystem::path& path);
/// Parses the same format from a YAML node (composition files embed it); `origin` names it.
ConfigResult<ParameterFile> parse_parameter_file(const YAML::Node& root, const std::string& origin);

/// Converts a YAML value to a parameter value: bool, integer, double, string, or a homogeneous
/// sequence of those (integers and doubles mixed become doubles).
ConfigResult<ParameterValue> yaml_to_parameter(const YAML::Node& node, const std::string& origin,
                                               const std::string& key);
/// The same for command-line text ("30", "2.5", "true", "[1, 2]", "laser").
ConfigResult<ParameterValue> parse_parameter_text(const std::string& text);

/// True when a section pattern applies to a node's fully qualified name.
bool node_pattern_matches(std::string_view pattern, std::string_view node_fqn);

/// The overrides for one node, wildcard sections first so that specific ones win.
std::vector<ParameterOverride> parameters_for_node(const std::vector<ParameterFile>& files,
                                                   std::string_view node_fqn);

}  // namespace vantage
