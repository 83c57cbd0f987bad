#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <vantage/serialization/cdr_codec.hpp>

namespace vantage::idl {

namespace {

class Writer {
 public:
  Writer() : out_{0x00, 0x01, 0x00, 0x00} {}  // CDR little endian
  void align(std::size_t n) {
    while ((out_.size() - 4) % n != 0) out_.push_back(0);
  }
  template <typename T>
  void put(T v) {
    align(sizeof(T));
    const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
    out_.insert(out_.end(), b, b + sizeof(T));
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size() + 1));
    out_.insert(out_.end(), s.begin(), s.end());
    out_.push_back(0);
  }
  std::vector<std::uint8_t> take() { return std::move(out_); }

 private:
  std::vector<std::uint8_t> out_;
};

// The value of `key` in a map, or an undefined node (yaml-cpp's operator[] on a missing key
// returns a node that throws when used).
YAML::Node child(const YAML::Node& map, const std::string& key) {
  if (map.IsMap()) {
    for (const auto& kv : map) {
      if (kv.first.Scalar() == key) return kv.second;
    }
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

class Encoder {
 public:
  Result<std::vector<std::uint8_t>, CdrError> run(const StructDef& def, const YAML::Node& node) {
    if (auto r = structure(def, node, ""); !r) return std::unexpected(r.error());
    return w_.take();
  }

 private:
  static std::string join(const std::string& path, const std::string& name) {
    return path.empty() ? name : path + "." + name;
  }

  Result<void, CdrError> structure(const StructDef& def, const YAML::Node& node, const std::string& path) {
    if (node.IsDefined() && !node.IsNull() && !node.IsMap()) {
      return fail(CdrError::kBadValue, "'{}' must be a map of the fields of {}",
                  path.empty() ? "the message" : path, def.name);
    }
    if (node.IsMap()) {
      for (const auto& kv : node) {
        const std::string key = kv.first.as<std::string>();
        bool known = false;
        for (const Field& f : def.fields) known = known || f.name == key;
        if (!known) {
          std::vector<std::string> names;
          for (const Field& f : def.fields) names.push_back(f.name);
          return fail(CdrError::kBadValue, "unknown field '{}' (fields of {}: {})", join(path, key),
                      def.name, fmt::join(names, ", "));
        }
      }
    }
    for (const Field& f : def.fields) {
      const YAML::Node value = child(node, f.name);
      if (auto r = this->value(*f.type, value, f.default_value, join(path, f.name)); !r) return r;
    }
    return {};
  }

  template <typename T>
  Result<void, CdrError> integer(const std::string& text, const std::string& path) {
    T v{};
    const char* begin = text.data() + (text.starts_with("+") ? 1 : 0);
    auto [p, ec] = std::from_chars(begin, text.data() + text.size(), v);
    if (ec != std::errc() || p != text.data() + text.size()) {
      return fail(CdrError::kBadValue, "'{}' = '{}' is not a {} integer in range [{}, {}]", path, text,
                  sizeof(T) * 8, static_cast<std::int64_t>(std::numeric_limits<T>::min()),
                  static_cast<std::uint64_t>(std::numeric_limits<T>::max()));
    }
    w_.put(v);
    return {};
  }

  template <typename T>
  Result<void, CdrError> real(const std::string& text, const std::string& path) {
    double v = 0;
    if (text == ".inf" || text == "inf") {
      v = INFINITY;
    } else if (text == "-.inf" || text == "-inf") {
      v = -INFINITY;
    } else if (text == ".nan" || text == "nan") {
      v = NAN;
    } else {
      const char* begin = text.data() + (text.starts_with("+") ? 1 : 0);
      auto [p, ec] = std::from_chars(begin, text.data() + text.size(), v);
      if (ec != std::errc() || p != text.data() + text.size()) {
        return fail(CdrError::kBadValue, "'{}' = '{}' is not a number", path, text);
      }
    }
    w_.put(static_cast<T>(v));
    return {};
  }

  Result<void, CdrError> primitive(Primitive p, const YAML::Node& v, const std::string& fallback,
                                   const std::string& path) {
    if (v.IsDefined() && !v.IsNull() && !v.IsScalar()) {
      return fail(CdrError::kBadValue, "'{}' must be a single {} value", path, primitive_name(p));
    }
    std::string text = v.IsScalar() ? v.Scalar() : fallback;
    if (p == Primitive::kBool) {
      if (text.empty() || text == "false" || text == "False" || text == "0") {
        w_.put(std::uint8_t{0});
      } else if (text == "true" || text == "True" || text == "1") {
        w_.put(std::uint8_t{1});
      } else {
        return fail(CdrError::kBadValue, "'{}' = '{}' is not true or false", path, text);
      }
      return {};
    }
    if (text.empty()) text = "0";
    switch (p) {
      case Primitive::kOctet:
      case Primitive::kChar:
      case Primitive::kUint8: return integer<std::uint8_t>(text, path);
      case Primitive::kInt8: return integer<std::int8_t>(text, path);
      case Primitive::kInt16: return integer<std::int16_t>(text, path);
      case Primitive::kUint16: return integer<std::uint16_t>(text, path);
      case Primitive::kInt32: return integer<std::int32_t>(text, path);
      case Primitive::kUint32: return integer<std::uint32_t>(text, path);
      case Primitive::kInt64: return integer<std::int64_t>(text, path);
      case Primitive::kUint64: return integer<std::uint64_t>(text, path);
      case Primitive::kFloat32: return real<float>(text, path);
      case Primitive::kFloat64: return real<double>(text, path);
      case Primitive::kBool: break;
    }
    return {};
  }

  Result<void, CdrError> value(const TypeNode& t, const YAML::Node& v, const std::string& fallback,
                               const std::string& path) {
    switch (t.kind) {
      case TypeNode::Kind::kPrimitive: return primitive(t.primitive, v, fallback, path);
      case TypeNode::Kind::kString: {
        if (v.IsDefined() && !v.IsNull() && !v.IsScalar()) {
          return fail(CdrError::kBadValue, "'{}' must be a string", path);
        }
        const std::string s = v.IsScalar() ? v.Scalar() : fallback;
        if (t.bound != 0 && s.size() > t.bound) {
          return fail(CdrError::kBadValue, "'{}' is longer than its bound {}", path, t.bound);
        }
        w_.put_string(s);
        return {};
      }
      case TypeNode::Kind::kStruct: return structure(*t.structure, v, path);
      case TypeNode::Kind::kSequence:
      case TypeNode::Kind::kArray: {
        if (v.IsDefined() && !v.IsNull() && !v.IsSequence()) {
          return fail(CdrError::kBadValue, "'{}' must be a list", path);
        }
        const std::size_t n = v.IsSequence() ? v.size() : 0;
        if (t.kind == TypeNode::Kind::kSequence) {
          if (t.bound != 0 && n > t.bound) {
            return fail(CdrError::kBadValue, "'{}' has {} elements, more than its bound {}", path, n, t.bound);
          }
          w_.put(static_cast<std::uint32_t>(n));
        } else if (n != 0 && n != t.bound) {
          return fail(CdrError::kBadValue, "'{}' must have exactly {} elements, has {}", path, t.bound, n);
        }
        const std::size_t count = t.kind == TypeNode::Kind::kArray ? t.bound : n;
        for (std::size_t i = 0; i < count; ++i) {
          const YAML::Node item = i < n ? v[i] : YAML::Node(YAML::NodeType::Undefined);
          if (auto r = value(*t.element, item, "", fmt::format("{}[{}]", path, i)); !r) return r;
        }
        return {};
      }
    }
    return {};
  }

  Writer w_;
};

}  // namespace

Result<std::vector<std::uint8_t>, CdrError> from_yaml(const StructDef& def, const YAML::Node& value) {
  return Encoder().run(def, value);
}

}  // namespace vantage::idl
