#include <vantage/serialization/idl_registry.hpp>

#include <map>
#include <mutex>
#include <string>

namespace vantage {

namespace {
struct Registry {
  std::mutex mutex;
  std::map<std::string, std::string_view, std::less<>> sources;
};
Registry& registry() {
  static Registry r;
  return r;
}
}  // namespace

bool register_idl_sources(std::span<const IdlSource> sources) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  for (const IdlSource& s : sources) r.sources.emplace(std::string(s.path), s.text);
  return true;
}

std::optional<std::string_view> find_idl_source(std::string_view path) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  auto it = r.sources.find(path);
  if (it == r.sources.end()) return std::nullopt;
  return it->second;
}

std::vector<IdlSource> all_idl_sources() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<IdlSource> out;
  for (const auto& [path, text] : r.sources) out.push_back({path, text});
  return out;
}

}  // namespace vantage
