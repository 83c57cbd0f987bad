#pragma once
// Error codes of the simulator. Messages name the file, line and key (worlds) or the option.

#include <string_view>

#include <vantage/base/result.hpp>

namespace vantage::sim {

enum class SimError {
  kWorldFolder,       ///< the world folder or its world.yaml / map.yaml is missing
  kMap,               ///< the map_server map cannot be loaded (bad YAML, missing image)
  kYaml,              ///< world.yaml or objects.yaml is malformed (syntax, unknown or missing key)
  kUnknownClass,      ///< an object class that is neither a COCO name nor "" (clutter)
  kObjectOutsideMap,  ///< an object footprint reaches beyond the map
  kPlacement,         ///< the placement number does not exist, or an object has no pose in it
  kStartBlocked,      ///< the robot's start pose collides with a wall or an object
  kNoFreeSpace,       ///< no free cell with the robot's clearance to start from
  kOption,            ///< an option is out of range or inconsistent
  kWrite,             ///< an output file cannot be written
};

std::string_view to_string(SimError code);

template <typename T>
using SimResult = Result<T, SimError>;

}  // namespace vantage::sim
