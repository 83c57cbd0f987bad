#include <vantage/component_loader.hpp>

#include <set>

#include <fmt/ranges.h>

#include <vantage/plugin_index.hpp>

namespace vantage {

std::string_view to_string(ComponentError code) {
  switch (code) {
    case ComponentError::kUnknownClass: return "unknown component class";
    case ComponentError::kLibraryLoad: return "component library failed to load";
    case ComponentError::kConstruction: return "component construction failed";
    case ComponentError::kConfiguration: return "component configuration rejected";
    case ComponentError::kNotFound: return "no such component";
    case ComponentError::kComposition: return "bad composition";
  }
  return "component error";
}

std::filesystem::path program_directory() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : exe.parent_path();
}

ComponentLoader::ComponentLoader() : search_path_(default_plugin_search_path()) {}
ComponentLoader::ComponentLoader(std::vector<std::filesystem::path> search_path)
    : search_path_(std::move(search_path)) {}

std::map<std::string, std::filesystem::path> ComponentLoader::index() const {
  return PluginIndex("components", search_path_).entries();
}

std::vector<ComponentType> ComponentLoader::available() const {
  std::vector<ComponentType> out;
  std::set<std::string> seen;
  for (const auto& [cls, lib] : index()) {
    out.push_back({cls, lib});
    seen.insert(cls);
  }
  for (const auto& cls : ComponentRegistry::instance().classes()) {
    if (!seen.contains(cls)) out.push_back({cls, {}});
  }
  return out;
}

Result<ComponentFactory, ComponentError> ComponentLoader::factory(const std::string& class_name) {
  if (auto f = ComponentRegistry::instance().find(class_name)) return *f;
  const auto idx = index();
  const auto it = idx.find(class_name);
  if (it == idx.end()) {
    std::vector<std::string> known;
    for (const auto& [cls, lib] : idx) known.push_back(cls);
    std::vector<std::string> dirs;
    for (const auto& d : search_path_) dirs.push_back(d.string());
    return fail(ComponentError::kUnknownClass,
                "no component class '{}' (search path: {}; known classes: {})", class_name,
                fmt::join(dirs, ":"), known.empty() ? std::string("none") : fmt::format("{}", fmt::join(known, ", ")));
  }
  if (auto opened = PluginIndex("components", search_path_).open_provider(class_name); !opened) {
    return fail(ComponentError::kLibraryLoad, "{}", opened.error().message);
  }
  if (auto f = ComponentRegistry::instance().find(class_name)) return *f;
  return fail(ComponentError::kUnknownClass,
              "{} is listed as providing '{}' but does not register it (VANTAGE_REGISTER_COMPONENT)",
              it->second.string(), class_name);
}

}  // namespace vantage
