#pragma once
// Strict reading of YAML configuration: every error names the file, line and key, and a map
// read with YamlMap rejects the keys nobody asked for (a misspelt option fails at start-up).

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <vantage/base/result.hpp>

namespace vantage {

enum class ConfigError {
  kFileNotFound,  ///< the file does not exist or cannot be read
  kSyntax,        ///< not valid YAML
  kUnknownKey,    ///< a key nobody reads (misspelt or unsupported)
  kMissingKey,    ///< a required key is absent
  kWrongType,     ///< the value has the wrong YAML type or cannot be converted
  kOutOfRange,    ///< the value is outside its documented range
  kInvalid,       ///< any other semantic error (inconsistent values, bad reference)
};

std::string_view to_string(ConfigError code);

template <typename T>
using ConfigResult = Result<T, ConfigError>;

/// Loads a whole YAML file. The error message starts with the file name (and line for syntax).
ConfigResult<YAML::Node> load_yaml_file(const std::filesystem::path& path);
/// Parses YAML text; `origin` names it in error messages (a file name or "<string>").
ConfigResult<YAML::Node> parse_yaml(const std::string& text, const std::string& origin);

/// "file:line" of a node (1-based line), or just the file when the node has no mark.
std::string yaml_location(const std::string& file, const YAML::Node& node);

/// Human-readable YAML type of a node ("map", "sequence", "scalar", "null").
std::string_view yaml_type_name(const YAML::Node& node);

/// Converts a scalar node to T (bool, integers, double, std::string), rejecting anything that
/// does not convert exactly (1.5 for an int, "abc" for a double, a map for a string).
template <typename T>
std::optional<T> yaml_convert(const YAML::Node& node);

/// A YAML mapping read key by key. Keys read with get/get_or/map/node are marked used;
/// finish() fails on the first key that was never read, naming it and its line.
class YamlMap {
 public:
  /// `path` is the dotted key path of this map inside the file ("" at the top), for messages.
  static ConfigResult<YamlMap> from(const YAML::Node& node, std::string file, std::string path = "");

  bool has(std::string_view key) const;
  std::vector<std::string> keys() const;

  template <typename T>
  ConfigResult<T> get(std::string_view key);
  template <typename T>
  ConfigResult<T> get_or(std::string_view key, T fallback);
  ConfigResult<YamlMap> map(std::string_view key);
  /// The raw node of a key (required); marks it used.
  ConfigResult<YAML::Node> node(std::string_view key);

  /// Fails with kUnknownKey on a key that was never read.
  ConfigResult<void> finish() const;

  /// "file:line: key 'path.key'" for a key of this map (its own line when absent).
  std::string where(std::string_view key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& yaml() const { return node_; }

 private:
  YamlMap(YAML::Node node, std::string file, std::string path)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}
  std::string full_key(std::string_view key) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string, std::less<>> used_;
};

/// Human name of T for messages ("integer", "number", ...).
template <typename T>
constexpr std::string_view yaml_expected_name() {
  if constexpr (std::is_same_v<T, bool>) {
    return "boolean";
  } else if constexpr (std::is_integral_v<T>) {
    return "integer";
  } else if constexpr (std::is_floating_point_v<T>) {
    return "number";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "string";
  } else {
    return "sequence";
  }
}

template <typename T>
std::optional<T> yaml_convert(const YAML::Node& node) {
  if constexpr (requires { typename T::value_type; } && !std::is_same_v<T, std::string>) {
    if (!node.IsSequence()) return std::nullopt;
    T out;
    for (const auto& item : node) {
      auto v = yaml_convert<typename T::value_type>(item);
      if (!v) return std::nullopt;
      out.push_back(*v);
    }
    return out;
  } else {
    if (!node.IsScalar()) return std::nullopt;
    const std::string& s = node.Scalar();
    if constexpr (std::is_same_v<T, std::string>) {
      return s;
    } else if constexpr (std::is_same_v<T, bool>) {
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
      return std::nullopt;
    } else {
      T value{};
      try {
        value = node.as<T>();
      } catch (const YAML::Exception&) {
        return std::nullopt;
      }
      return value;
    }
  }
}

template <typename T>
ConfigResult<T> YamlMap::get(std::string_view key) {
  if (!has(key)) {
    return fail(ConfigError::kMissingKey, "{}: missing required key '{}'", yaml_location(file_, node_),
                full_key(key));
  }
  used_.emplace(key);
  const YAML::Node value = node_[std::string(key)];
  auto converted = yaml_convert<T>(value);
  if (!converted) {
    return fail(ConfigError::kWrongType, "{}: key '{}' must be a {}, got {} '{}'",
                yaml_location(file_, value), full_key(key), yaml_expected_name<T>(),
                yaml_type_name(value), value.IsScalar() ? value.Scalar() : std::string("..."));
  }
  return *converted;
}

template <typename T>
ConfigResult<T> YamlMap::get_or(std::string_view key, T fallback) {
  if (!has(key)) return fallback;
  return get<T>(key);
}

/// Range check for a value read from `map` at `key`: lo <= value <= hi.
template <typename T>
ConfigResult<T> check_range(const YamlMap& map, std::string_view key, T value, T lo, T hi) {
  if (value < lo || value > hi) {
    return fail(ConfigError::kOutOfRange, "{}: {} is out of range [{}, {}]", map.where(key),
                value, lo, hi);
  }
  return value;
}

}  // namespace vantage
