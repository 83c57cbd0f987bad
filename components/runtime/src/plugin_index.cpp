#include <vantage/plugin_index.hpp>

#include <dlfcn.h>

#include <cstdlib>
#include <fstream>
#include <mutex>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <vantage/component_loader.hpp>

namespace vantage {

std::vector<std::filesystem::path> default_plugin_search_path() {
  std::vector<std::filesystem::path> out;
  if (const char* env = std::getenv("VANTAGE_COMPONENT_PATH")) {
    const std::string s(env);
    std::size_t start = 0;
    while (start <= s.size()) {
      const std::size_t end = s.find(':', start);
      const std::string dir = s.substr(start, end == std::string::npos ? end : end - start);
      if (!dir.empty()) out.emplace_back(dir);
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  out.push_back(program_directory().parent_path() / "lib");
  return out;
}

PluginIndex::PluginIndex(std::string kind, std::vector<std::filesystem::path> search_path)
    : kind_(std::move(kind)), search_path_(std::move(search_path)) {}

std::map<std::string, std::filesystem::path> PluginIndex::entries() const {
  std::map<std::string, std::filesystem::path> out;
  const std::string extension = "." + kind_;
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (entry.path().extension() != extension) continue;
      const std::filesystem::path library = dir / ("lib" + entry.path().stem().string() + ".so");
      std::ifstream in(entry.path());
      std::string line;
      while (std::getline(in, line)) {
        if (line.empty() || line.front() == '#') continue;
        out.emplace(line, library);  // earlier folders of the path win
      }
    }
  }
  return out;
}

Result<std::filesystem::path, PluginError> PluginIndex::open_provider(const std::string& name) const {
  static std::mutex mutex;
  static std::set<std::filesystem::path> opened;
  const auto idx = entries();
  const auto it = idx.find(name);
  if (it == idx.end()) {
    std::vector<std::string> known;
    for (const auto& [n, lib] : idx) known.push_back(n);
    std::vector<std::string> dirs;
    for (const auto& d : search_path_) dirs.push_back(d.string());
    return fail(PluginError::kUnknownName, "no .{} index lists '{}' (search path: {}; listed: {})",
                kind_, name, fmt::join(dirs, ":"),
                known.empty() ? std::string("none") : fmt::format("{}", fmt::join(known, ", ")));
  }
  const std::lock_guard lock(mutex);
  if (!opened.contains(it->second)) {
    dlerror();
    void* handle = dlopen(it->second.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = dlerror();
      return fail(PluginError::kLibraryLoad, "cannot load {} (listed for '{}'): {}",
                  it->second.string(), name, why != nullptr ? why : "unknown error");
    }
    opened.insert(it->second);
  }
  return it->second;
}

}  // namespace vantage
