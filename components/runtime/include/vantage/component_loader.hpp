#pragma once
// Finds component classes in plugin libraries: reads the <library>.components index files of
// the search path (plugin_index.hpp), opens the library of a class on first use and returns
// its factory.
// Libraries stay loaded for the life of the process (unloading a component destroys the node).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <vantage/base/result.hpp>
#include <vantage/component.hpp>

namespace vantage {

enum class ComponentError {
  kUnknownClass,   ///< no index lists the class and it is not built in
  kLibraryLoad,    ///< the library exists in an index but cannot be opened
  kConstruction,   ///< the constructor threw
  kConfiguration,  ///< parameters or configuration rejected (unknown key, wrong type, range)
  kNotFound,       ///< no loaded component has that id
  kComposition,    ///< the composition file is missing or malformed
};
std::string_view to_string(ComponentError code);

struct ComponentType {
  std::string class_name;
  std::filesystem::path library;  ///< empty for classes built into the program
};

class ComponentLoader {
 public:
  /// Search path from VANTAGE_COMPONENT_PATH and the program's own lib/ folder.
  ComponentLoader();
  explicit ComponentLoader(std::vector<std::filesystem::path> search_path);

  /// Every class of the indexes, plus those built into the program.
  std::vector<ComponentType> available() const;
  Result<ComponentFactory, ComponentError> factory(const std::string& class_name);
  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }

 private:
  std::map<std::string, std::filesystem::path> index() const;

  std::vector<std::filesystem::path> search_path_;
};

/// The folder of the running program (for lib/ and share/ next to bin/).
std::filesystem::path program_directory();

}  // namespace vantage
