#include <vantage/component_loader.hpp>

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <set>

#include <fmt/ranges.h>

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

namespace {

std::vector<std::filesystem::path> default_search_path() {
  std::vector<std::filesystem::path> out;
  if (const char* env = std::getenv("VANTAGE_COMPONENT_PATH")) {
    std::string s(env);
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

}  // namespace

ComponentLoader::ComponentLoader() : search_path_(default_search_path()) {}
ComponentLoader::ComponentLoader(std::vector<std::filesystem::path> search_path)
    : search_path_(std::move(search_path)) {}

std::map<std::string, std::filesystem::path> ComponentLoader::index() const {
  std::map<std::string, std::filesystem::path> out;
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (entry.path().extension() != ".components") continue;
      const std::filesystem::path library =
          dir / ("lib" + entry.path().stem().string() + ".so");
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
  std::lock_guard lock(mutex_);
  if (!opened_.contains(it->second)) {
    dlerror();
    void* handle = dlopen(it->second.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = dlerror();
      return fail(ComponentError::kLibraryLoad, "cannot load {} (listed for '{}'): {}",
                  it->second.string(), class_name, why ? why : "unknown error");
    }
    opened_.emplace(it->second, handle);
  }
  if (auto f = ComponentRegistry::instance().find(class_name)) return *f;
  return fail(ComponentError::kUnknownClass,
              "{} is listed as providing '{}' but does not register it (VANTAGE_REGISTER_COMPONENT)",
              it->second.string(), class_name);
}

}  // namespace vantage
