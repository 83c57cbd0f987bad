#include <vantage/base/yaml_reader.hpp>

#include <fstream>
#include <sstream>

namespace vantage {

std::string_view to_string(ConfigError code) {
  switch (code) {
    case ConfigError::kFileNotFound: return "file not found";
    case ConfigError::kSyntax: return "syntax error";
    case ConfigError::kUnknownKey: return "unknown key";
    case ConfigError::kMissingKey: return "missing key";
    case ConfigError::kWrongType: return "wrong type";
    case ConfigError::kOutOfRange: return "out of range";
    case ConfigError::kInvalid: return "invalid value";
  }
  return "unknown error";
}

ConfigResult<YAML::Node> parse_yaml(const std::string& text, const std::string& origin) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return fail(ConfigError::kSyntax, "{}:{}:{}: {}", origin, e.mark.line + 1, e.mark.column + 1,
                e.msg);
  } catch (const YAML::Exception& e) {
    return fail(ConfigError::kSyntax, "{}: {}", origin, e.what());
  }
}

ConfigResult<YAML::Node> load_yaml_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    return fail(ConfigError::kFileNotFound, "{}: cannot open file (does it exist?)", path.string());
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_yaml(text.str(), path.string());
}

std::string yaml_location(const std::string& file, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.is_null() || mark.line < 0) return file;
  return file + ":" + std::to_string(mark.line + 1);
}

std::string_view yaml_type_name(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsMap()) return "map";
  if (node.IsSequence()) return "sequence";
  return "scalar";
}

ConfigResult<YamlMap> YamlMap::from(const YAML::Node& node, std::string file, std::string path) {
  if (!node.IsMap()) {
    const std::string what = path.empty() ? std::string("the document") : "key '" + path + "'";
    return fail(ConfigError::kWrongType, "{}: {} must be a map, got {}", yaml_location(file, node),
                what, yaml_type_name(node));
  }
  return YamlMap(node, std::move(file), std::move(path));
}

bool YamlMap::has(std::string_view key) const {
  for (const auto& kv : node_) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return true;
  }
  return false;
}

std::vector<std::string> YamlMap::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_) out.push_back(kv.first.Scalar());
  return out;
}

ConfigResult<YamlMap> YamlMap::map(std::string_view key) {
  auto n = node(key);
  if (!n) return std::unexpected(n.error());
  return YamlMap::from(*n, file_, full_key(key));
}

ConfigResult<YAML::Node> YamlMap::node(std::string_view key) {
  if (!has(key)) {
    return fail(ConfigError::kMissingKey, "{}: missing required key '{}'", yaml_location(file_, node_),
                full_key(key));
  }
  used_.emplace(key);
  return node_[std::string(key)];
}

ConfigResult<void> YamlMap::finish() const {
  for (const auto& kv : node_) {
    const std::string& key = kv.first.Scalar();
    if (!used_.contains(key)) {
      return fail(ConfigError::kUnknownKey, "{}: unknown key '{}'", yaml_location(file_, kv.first),
                  full_key(key));
    }
  }
  return {};
}

std::string YamlMap::where(std::string_view key) const {
  for (const auto& kv : node_) {
    if (kv.first.Scalar() == key) {
      return yaml_location(file_, kv.second) + ": key '" + full_key(key) + "'";
    }
  }
  return yaml_location(file_, node_) + ": key '" + full_key(key) + "'";
}

std::string YamlMap::full_key(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

}  // namespace vantage
