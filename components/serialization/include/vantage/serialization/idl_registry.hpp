#pragma once
// The IDL text of every interface type built into the program, by path ("sensor_msgs/msg/LaserScan"
// for idl/sensor_msgs/msg/LaserScan.idl). Tools parse it to decode samples of any known type.

#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace vantage {

struct IdlSource {
  std::string_view path;  ///< "<pkg>/<msg|srv>/<Type>", no extension
  std::string_view text;
};

/// Adds sources (called by the generated type-support code at load time). Returns true.
bool register_idl_sources(std::span<const IdlSource> sources);
/// The registered text of one IDL path, if any.
std::optional<std::string_view> find_idl_source(std::string_view path);
/// Every registered source.
std::vector<IdlSource> all_idl_sources();

}  // namespace vantage
