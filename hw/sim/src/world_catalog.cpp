#include <algorithm>
#include <system_error>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <vantage/sim/world_catalog.hpp>

namespace vantage::sim {
namespace {

bool is_world_folder(const std::filesystem::path& folder) {
  std::error_code ec;
  return std::filesystem::is_directory(folder, ec) &&
         (std::filesystem::is_regular_file(folder / "world.yaml", ec) ||
          std::filesystem::is_regular_file(folder / "map.yaml", ec));
}

}  // namespace

std::vector<std::string> list_worlds(const std::filesystem::path& worlds_folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(worlds_folder, ec)) {
    if (is_world_folder(entry.path())) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

SimResult<std::filesystem::path> find_world(std::string_view name_or_path,
                                            const std::filesystem::path& worlds_folder) {
  if (name_or_path.empty()) return fail(SimError::kWorldFolder, "no world given");
  if (name_or_path.find('/') != std::string_view::npos) {
    const std::filesystem::path folder(name_or_path);
    if (is_world_folder(folder)) return folder;
    return fail(SimError::kWorldFolder, "{}: not a world folder (no world.yaml or map.yaml)",
                folder.string());
  }
  const std::filesystem::path folder = worlds_folder / name_or_path;
  if (is_world_folder(folder)) return folder;
  const auto known = list_worlds(worlds_folder);
  if (known.empty()) {
    return fail(SimError::kWorldFolder, "unknown world '{}': {} holds no worlds", name_or_path,
                worlds_folder.string());
  }
  return fail(SimError::kWorldFolder, "unknown world '{}': the worlds in {} are {}", name_or_path,
              worlds_folder.string(), fmt::join(known, ", "));
}

}  // namespace vantage::sim
