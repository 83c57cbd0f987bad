#include <vantage/parameter_file.hpp>

#include <algorithm>
#include <charconv>
#include <functional>
#include <cmath>
#include <regex>

namespace vantage {

namespace {

enum class ScalarKind { kBool, kInteger, kDouble, kString };

ScalarKind classify(const YAML::Node& node, bool& b, std::int64_t& i, double& d) {
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") return ScalarKind::kString;  // quoted
  if (s == "true" || s == "True" || s == "TRUE") {
    b = true;
    return ScalarKind::kBool;
  }
  if (s == "false" || s == "False" || s == "FALSE") {
    b = false;
    return ScalarKind::kBool;
  }
  static const std::regex kInt("^[-+]?[0-9]+$");
  if (std::regex_match(s, kInt)) {
    const char* begin = s.data() + (s.front() == '+' ? 1 : 0);
    auto [p, ec] = std::from_chars(begin, s.data() + s.size(), i);
    if (ec == std::errc() && p == s.data() + s.size()) return ScalarKind::kInteger;
  }
  if (s == ".inf" || s == "+.inf" || s == ".Inf") {
    d = INFINITY;
    return ScalarKind::kDouble;
  }
  if (s == "-.inf" || s == "-.Inf") {
    d = -INFINITY;
    return ScalarKind::kDouble;
  }
  if (s == ".nan" || s == ".NaN") {
    d = NAN;
    return ScalarKind::kDouble;
  }
  static const std::regex kFloat("^[-+]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][-+]?[0-9]+)?$");
  if (std::regex_match(s, kFloat)) {
    const char* begin = s.data() + (s.front() == '+' ? 1 : 0);
    auto [p, ec] = std::from_chars(begin, s.data() + s.size(), d);
    if (ec == std::errc() && p == s.data() + s.size()) return ScalarKind::kDouble;
  }
  return ScalarKind::kString;
}

void flatten(const YAML::Node& node, const std::string& prefix, const std::string& origin,
             std::vector<ParameterOverride>& out, std::vector<std::string>& errors) {
  for (const auto& kv : node) {
    const std::string key = prefix + kv.first.Scalar();
    if (kv.second.IsMap()) {
      flatten(kv.second, key + ".", origin, out, errors);
      continue;
    }
    if (kv.second.IsNull()) {  // a null value has no position of its own: name the key's line
      errors.push_back(fmt::format("{}: parameter '{}' has no value (null)",
                                   yaml_location(origin, kv.first), key));
      continue;
    }
    auto value = yaml_to_parameter(kv.second, origin, key);
    if (!value) {
      errors.push_back(value.error().message);
      continue;
    }
    out.push_back({key, *value, yaml_location(origin, kv.first)});
  }
}

Result<void, ConfigError> walk(const YAML::Node& node, const std::string& path,
                               const std::string& origin, ParameterFile& file) {
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    if (key == "ros__parameters") {
      if (!kv.second.IsMap()) {
        return fail(ConfigError::kWrongType, "{}: 'ros__parameters' of '{}' must be a map",
                    yaml_location(origin, kv.first), path);
      }
      ParameterFileSection section;
      section.node_pattern = path.empty() ? "/" : path;
      std::vector<std::string> errors;
      flatten(kv.second, "", origin, section.parameters, errors);
      if (!errors.empty()) return fail(ConfigError::kWrongType, "{}", errors.front());
      file.sections.push_back(std::move(section));
      continue;
    }
    if (!kv.second.IsMap()) {
      return fail(ConfigError::kInvalid,
                  "{}: '{}' is not a node or namespace (expected '<node>: ros__parameters: ...')",
                  yaml_location(origin, kv.first), key);
    }
    std::string next = path;
    if (key.front() != '/') next += '/';
    next += key;
    if (auto r = walk(kv.second, next, origin, file); !r) return r;
  }
  return {};
}

bool glob(std::string_view pattern, std::string_view name) {
  // Tokens separated by '/': "*" matches one token, "**" any number (also none).
  auto split = [](std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    while (start < s.size()) {
      if (s[start] == '/') {
        ++start;
        continue;
      }
      const std::size_t end = s.find('/', start);
      out.push_back(s.substr(start, end == std::string_view::npos ? end : end - start));
      if (end == std::string_view::npos) break;
      start = end + 1;
    }
    return out;
  };
  const auto p = split(pattern);
  const auto n = split(name);
  std::function<bool(std::size_t, std::size_t)> match = [&](std::size_t i, std::size_t j) -> bool {
    if (i == p.size()) return j == n.size();
    if (p[i] == "**") {
      for (std::size_t k = j; k <= n.size(); ++k) {
        if (match(i + 1, k)) return true;
      }
      return false;
    }
    if (j == n.size()) return false;
    if (p[i] == "*" || p[i] == n[j]) return match(i + 1, j + 1);
    return false;
  };
  return match(0, 0);
}

}  // namespace

ConfigResult<ParameterValue> yaml_to_parameter(const YAML::Node& node, const std::string& origin,
                                               const std::string& key) {
  bool b = false;
  std::int64_t i = 0;
  double d = 0;
  if (node.IsScalar()) {
    switch (classify(node, b, i, d)) {
      case ScalarKind::kBool: return ParameterValue(b);
      case ScalarKind::kInteger: return ParameterValue(i);
      case ScalarKind::kDouble: return ParameterValue(d);
      case ScalarKind::kString: return ParameterValue(node.Scalar());
    }
  }
  if (node.IsSequence()) {
    std::vector<ScalarKind> kinds;
    std::vector<bool> bools;
    std::vector<std::int64_t> ints;
    std::vector<double> doubles;
    std::vector<std::string> strings;
    for (const auto& item : node) {
      if (!item.IsScalar()) {
        return fail(ConfigError::kWrongType, "{}: parameter '{}' must be a list of plain values",
                    yaml_location(origin, item), key);
      }
      const ScalarKind k = classify(item, b, i, d);
      kinds.push_back(k);
      bools.push_back(b);
      ints.push_back(i);
      doubles.push_back(k == ScalarKind::kInteger ? static_cast<double>(i) : d);
      strings.push_back(item.Scalar());
    }
    if (kinds.empty()) return ParameterValue(std::vector<std::string>{});
    auto all = [&](auto pred) { return std::all_of(kinds.begin(), kinds.end(), pred); };
    if (all([](ScalarKind k) { return k == ScalarKind::kBool; })) return ParameterValue(bools);
    if (all([](ScalarKind k) { return k == ScalarKind::kInteger; })) return ParameterValue(ints);
    if (all([](ScalarKind k) { return k == ScalarKind::kInteger || k == ScalarKind::kDouble; })) {
      return ParameterValue(doubles);
    }
    if (all([](ScalarKind k) { return k == ScalarKind::kString; })) return ParameterValue(strings);
    return fail(ConfigError::kWrongType, "{}: parameter '{}' mixes value types in one list",
                yaml_location(origin, node), key);
  }
  return fail(ConfigError::kWrongType, "{}: parameter '{}' has no value (null)",
              yaml_location(origin, node), key);
}

ConfigResult<ParameterValue> parse_parameter_text(const std::string& text) {
  auto doc = parse_yaml(text, "command line");
  if (!doc) return std::unexpected(doc.error());
  if (doc->IsNull()) return ParameterValue(std::string());
  return yaml_to_parameter(*doc, "command line", "value");
}

ConfigResult<ParameterFile> parse_parameter_file(const YAML::Node& root, const std::string& origin) {
  ParameterFile file;
  file.path = origin;
  if (root.IsNull()) return file;
  if (!root.IsMap()) {
    return fail(ConfigError::kWrongType, "{}: a parameter file must be a map of node names",
                yaml_location(origin, root));
  }
  if (auto r = walk(root, "", origin, file); !r) return std::unexpected(r.error());
  return file;
}

ConfigResult<ParameterFile> load_parameter_file(const std::filesystem::path& path) {
  auto doc = load_yaml_file(path);
  if (!doc) return std::unexpected(doc.error());
  return parse_parameter_file(*doc, path.string());
}

bool node_pattern_matches(std::string_view pattern, std::string_view node_fqn) {
  return glob(pattern, node_fqn);
}

std::vector<ParameterOverride> parameters_for_node(const std::vector<ParameterFile>& files,
                                                   std::string_view node_fqn) {
  std::vector<ParameterOverride> wildcard, specific;
  for (const auto& f : files) {
    for (const auto& s : f.sections) {
      if (!node_pattern_matches(s.node_pattern, node_fqn)) continue;
      auto& target = s.node_pattern.find('*') != std::string::npos ? wildcard : specific;
      target.insert(target.end(), s.parameters.begin(), s.parameters.end());
    }
  }
  wildcard.insert(wildcard.end(), specific.begin(), specific.end());
  return wildcard;
}

}  // namespace vantage
