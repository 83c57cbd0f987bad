#pragma once
// Finding worlds: by the name of a shipped world (a sub-folder of the worlds folder, e.g.
// config/worlds/perch_office) or by a path to a world folder.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <vantage/sim/error.hpp>

namespace vantage::sim {

/// The folder of a world. `name_or_path` is a path when it contains a '/' (absolute, or
/// relative to the working directory), else the name of a folder in `worlds_folder`. A world
/// folder holds a world.yaml or a map.yaml. kWorldFolder when there is none; the message lists
/// the worlds of `worlds_folder`.
SimResult<std::filesystem::path> find_world(std::string_view name_or_path,
                                            const std::filesystem::path& worlds_folder);

/// The names of the worlds in `worlds_folder` (sub-folders with a world.yaml or map.yaml),
/// sorted; empty when the folder does not exist.
std::vector<std::string> list_worlds(const std::filesystem::path& worlds_folder);

}  // namespace vantage::sim
