#pragma once
// Plugin libraries found through index files. The build writes, next to each plugin library
// lib<target>.so, an index <target>.<kind> naming what the library provides, one name a line:
// <target>.components lists component classes (read by ComponentLoader), <target>.planners
// goal selectors (read by the exploration manager). A library registers what it provides when
// it is opened, from static initialisers, and stays open for the life of the process.
// The search path is VANTAGE_COMPONENT_PATH (colon separated), then the lib/ folder next to the
// program's bin/.

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <vantage/base/result.hpp>

namespace vantage {

enum class PluginError {
  kUnknownName,  ///< no index of the search path lists the name
  kLibraryLoad,  ///< the library an index names cannot be opened
};

/// VANTAGE_COMPONENT_PATH's folders, then the program's lib/.
std::vector<std::filesystem::path> default_plugin_search_path();

class PluginIndex {
 public:
  /// `kind`: the index files' extension without the dot ("components", "planners").
  explicit PluginIndex(std::string kind,
                       std::vector<std::filesystem::path> search_path = default_plugin_search_path());

  /// Name -> library, earlier folders of the search path first.
  std::map<std::string, std::filesystem::path> entries() const;
  /// Opens (once per process) the library that lists `name`; returns its path.
  Result<std::filesystem::path, PluginError> open_provider(const std::string& name) const;
  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }
  const std::string& kind() const { return kind_; }

 private:
  std::string kind_;
  std::vector<std::filesystem::path> search_path_;
};

}  // namespace vantage
