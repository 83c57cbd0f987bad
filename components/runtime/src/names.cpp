#include <vantage/names.hpp>

#include <cctype>

namespace vantage {

namespace {

bool valid_token(std::string_view t) {
  if (t.empty() || std::isdigit(static_cast<unsigned char>(t.front()))) return false;
  for (char c : t) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

// A fully qualified name: "/" followed by valid tokens separated by single slashes.
bool valid_absolute(std::string_view n) {
  if (n.size() < 2 || n.front() != '/' || n.back() == '/') return false;
  std::size_t start = 1;
  while (start <= n.size()) {
    const std::size_t end = n.find('/', start);
    const std::string_view token = n.substr(start, end == std::string_view::npos ? end : end - start);
    if (!valid_token(token)) return false;
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return true;
}

}  // namespace

std::string join_name(std::string_view ns, std::string_view name) {
  std::string out(ns.empty() ? "/" : ns);
  if (out.back() != '/') out += '/';
  out += name;
  return out;
}

Result<std::string, NameError> resolve_topic_name(std::string_view name, std::string_view node_name,
                                                  std::string_view node_namespace,
                                                  const std::vector<Remapping>& remappings) {
  std::string resolved;
  if (name.empty()) return fail(NameError::kInvalid, "topic name is empty");
  if (name.front() == '/') {
    resolved = std::string(name);
  } else if (name.front() == '~') {
    if (name.size() > 1 && name[1] != '/') {
      return fail(NameError::kInvalid, "'{}': '~' must be followed by '/'", name);
    }
    resolved = join_name(join_name(node_namespace, node_name), name.size() > 2 ? name.substr(2) : "");
    if (name.size() <= 2) resolved.pop_back();
  } else {
    resolved = join_name(node_namespace, name);
  }
  for (const Remapping& r : remappings) {
    if (r.from == name || r.from == resolved) {
      auto target = resolve_topic_name(r.to, node_name, node_namespace);
      if (!target) return target;
      resolved = *target;
      break;
    }
  }
  if (!valid_absolute(resolved)) {
    return fail(NameError::kInvalid,
                "'{}' (resolved '{}') is not a valid topic name: use letters, digits and '_' "
                "in tokens separated by single '/', not starting with a digit",
                name, resolved);
  }
  return resolved;
}

std::string dds_topic_name(std::string_view ros_name) {
  return "rt" + std::string(ros_name);
}
std::string dds_request_topic(std::string_view service_name) {
  return "rq" + std::string(service_name) + "Request";
}
std::string dds_reply_topic(std::string_view service_name) {
  return "rr" + std::string(service_name) + "Reply";
}

std::string ros_topic_name(std::string_view dds_name) {
  if (dds_name.starts_with("rt/")) return std::string(dds_name.substr(2));
  return {};
}

std::string ros_type_name(std::string_view dds_type) {
  // pkg::msg::dds_::Type_ -> pkg/msg/Type
  const std::size_t dds = dds_type.find("::dds_::");
  if (dds == std::string_view::npos || !dds_type.ends_with("_")) return std::string(dds_type);
  std::string prefix(dds_type.substr(0, dds));
  std::string type(dds_type.substr(dds + 8, dds_type.size() - dds - 9));
  std::string out;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (prefix.compare(i, 2, "::") == 0) {
      out += '/';
      ++i;
    } else {
      out += prefix[i];
    }
  }
  return out + "/" + type;
}

}  // namespace vantage
