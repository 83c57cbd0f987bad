#include <vantage/serialization/cdr_codec.hpp>

#include <bit>
#include <cmath>
#include <cstring>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace vantage::idl {

namespace {

constexpr std::size_t kHeaderSize = 4;

// Smallest number of payload bytes one value of a type can take, alignment ignored.
std::size_t min_size(const TypeNode& t);
std::size_t min_size(const StructDef& def) {
  std::size_t n = 0;
  for (const Field& f : def.fields) n += min_size(*f.type);
  return n;
}
std::size_t min_size(const TypeNode& t) {
  switch (t.kind) {
    case TypeNode::Kind::kPrimitive: return primitive_size(t.primitive);
    case TypeNode::Kind::kString:
    case TypeNode::Kind::kSequence: return 4;
    case TypeNode::Kind::kArray: return t.bound * min_size(*t.element);
    case TypeNode::Kind::kStruct: return min_size(*t.structure);
  }
  return 1;
}

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size, bool swap)
      : data_(data), size_(size), swap_(swap) {}

  bool align(std::size_t a) {
    const std::size_t pad = (a - pos_ % a) % a;
    if (pos_ + pad > size_) return false;
    pos_ += pad;
    return true;
  }
  bool skip(std::size_t bytes) {
    if (bytes > size_ - pos_) return false;
    pos_ += bytes;
    return true;
  }
  template <typename T>
  bool read(T& value) {
    if (!align(sizeof(T)) || sizeof(T) > size_ - pos_) return false;
    std::memcpy(&value, data_ + pos_, sizeof(T));
    if (swap_ && sizeof(T) > 1) {
      auto* b = reinterpret_cast<std::uint8_t*>(&value);
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    pos_ += sizeof(T);
    return true;
  }
  const std::uint8_t* here() const { return data_ + pos_; }
  std::size_t remaining() const { return size_ - pos_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool swap_;
};

std::string float_text(double v, bool json) {
  if (std::isnan(v)) return json ? "\"nan\"" : ".nan";
  if (std::isinf(v)) return json ? (v > 0 ? "\"inf\"" : "\"-inf\"") : (v > 0 ? ".inf" : "-.inf");
  return fmt::format("{}", v);
}

std::string with_point(std::string s) {
  if (s.find_first_of(".en\"") == std::string::npos) s += ".0";
  return s;
}

// Receives the decoded values in order. Validation uses no visitor at all.
class Visitor {
 public:
  virtual ~Visitor() = default;
  virtual void begin_struct(const StructDef& def) = 0;
  virtual void field(const std::string& name) = 0;
  virtual void end_struct() = 0;
  /// Returns false to skip the elements' content (still walked, for validation).
  virtual bool begin_list(const TypeNode& list, std::size_t count) = 0;
  /// Returns false for elements beyond what is shown (walked without output).
  virtual bool element(std::size_t index, std::size_t count) = 0;
  virtual void end_list(std::size_t count) = 0;
  virtual void scalar(const std::string& text, bool is_string) = 0;
};

class Walker {
 public:
  Walker(Reader& reader, Visitor* visitor) : r_(reader), v_(visitor) {}

  Result<void, CdrError> structure(const StructDef& def) {
    if (v_) v_->begin_struct(def);
    for (const Field& f : def.fields) {
      path_.push_back(f.name);
      if (v_) v_->field(f.name);
      if (auto res = value(*f.type); !res) return res;
      path_.pop_back();
    }
    if (v_) v_->end_struct();
    return {};
  }

 private:
  Result<void, CdrError> truncated() const {
    return fail(CdrError::kTruncated, "field '{}' runs past the end of the payload", field_path());
  }
  std::string field_path() const { return fmt::format("{}", fmt::join(path_, ".")); }

  template <typename T>
  Result<void, CdrError> primitive_as() {
    T v{};
    if (!r_.read(v)) return truncated();
    if (!v_) return {};
    if constexpr (std::is_floating_point_v<T>) {
      v_->scalar(with_point(std::is_same_v<T, float> ? (std::isfinite(v) ? fmt::format("{}", v) : float_text(v, json_))
                                                     : float_text(v, json_)),
                 false);
    } else if constexpr (sizeof(T) == 8) {
      v_->scalar(json_ ? fmt::format("\"{}\"", v) : fmt::format("{}", v), false);
    } else {
      v_->scalar(fmt::format("{}", static_cast<std::conditional_t<sizeof(T) == 1, int, T>>(v)), false);
    }
    return {};
  }

  Result<void, CdrError> primitive(Primitive p) {
    switch (p) {
      case Primitive::kBool: {
        std::uint8_t b = 0;
        if (!r_.read(b)) return truncated();
        if (v_) v_->scalar(b ? "true" : "false", false);
        return {};
      }
      case Primitive::kOctet:
      case Primitive::kUint8:
      case Primitive::kChar: return primitive_as<std::uint8_t>();
      case Primitive::kInt8: return primitive_as<std::int8_t>();
      case Primitive::kInt16: return primitive_as<std::int16_t>();
      case Primitive::kUint16: return primitive_as<std::uint16_t>();
      case Primitive::kInt32: return primitive_as<std::int32_t>();
      case Primitive::kUint32: return primitive_as<std::uint32_t>();
      case Primitive::kInt64: return primitive_as<std::int64_t>();
      case Primitive::kUint64: return primitive_as<std::uint64_t>();
      case Primitive::kFloat32: return primitive_as<float>();
      case Primitive::kFloat64: return primitive_as<double>();
    }
    return {};
  }

  Result<void, CdrError> string(std::size_t bound) {
    std::uint32_t length = 0;
    if (!r_.read(length)) return truncated();
    if (length > r_.remaining()) {
      return fail(CdrError::kBadLength, "string '{}' claims {} bytes, {} remain", field_path(),
                  length, r_.remaining());
    }
    const std::size_t chars = length > 0 ? length - 1 : 0;
    if (bound != 0 && chars > bound) {
      return fail(CdrError::kBadLength, "string '{}' of {} chars exceeds its bound {}",
                  field_path(), chars, bound);
    }
    if (v_) {
      std::string s(reinterpret_cast<const char*>(r_.here()), chars);
      if (auto nul = s.find('\0'); nul != std::string::npos) s.resize(nul);
      v_->scalar(s, true);
    }
    r_.skip(length);
    return {};
  }

  Result<void, CdrError> value(const TypeNode& t) {
    switch (t.kind) {
      case TypeNode::Kind::kPrimitive: return primitive(t.primitive);
      case TypeNode::Kind::kString: return string(t.bound);
      case TypeNode::Kind::kStruct: return structure(*t.structure);
      case TypeNode::Kind::kSequence:
      case TypeNode::Kind::kArray: {
        std::size_t count = t.bound;
        if (t.kind == TypeNode::Kind::kSequence) {
          std::uint32_t n = 0;
          if (!r_.read(n)) return truncated();
          count = n;
          if (t.bound != 0 && count > t.bound) {
            return fail(CdrError::kBadLength, "sequence '{}' of {} elements exceeds its bound {}",
                        field_path(), count, t.bound);
          }
        }
        const std::size_t element_min = std::max<std::size_t>(1, min_size(*t.element));
        if (count > r_.remaining() / element_min) {
          return fail(CdrError::kBadLength, "'{}' claims {} elements, only {} bytes remain",
                      field_path(), count, r_.remaining());
        }
        return elements(t, count);
      }
    }
    return {};
  }

  Result<void, CdrError> elements(const TypeNode& t, std::size_t count) {
    const TypeNode& e = *t.element;
    Visitor* saved = v_;
    const bool opened = v_ != nullptr && v_->begin_list(t, count);
    if (!opened) v_ = nullptr;
    if (!v_ && e.kind == TypeNode::Kind::kPrimitive) {
      // Nothing to show: skip primitive arrays in one step.
      const std::size_t size = primitive_size(e.primitive);
      v_ = saved;
      if (count > 0 && (!r_.align(size) || !r_.skip(count * size))) return truncated();
      return {};
    }
    for (std::size_t i = 0; i < count; ++i) {
      Visitor* outer = v_;
      if (v_ && !v_->element(i, count)) v_ = nullptr;
      auto res = value(e);
      v_ = outer;
      if (!res) {
        v_ = saved;
        return res;
      }
    }
    v_ = saved;
    if (opened) v_->end_list(count);
    return {};
  }

 public:
  bool json_ = false;

 private:
  Reader& r_;
  Visitor* v_;
  std::vector<std::string> path_;
};

std::string type_label(const TypeNode& t) {
  switch (t.kind) {
    case TypeNode::Kind::kPrimitive: return std::string(primitive_name(t.primitive));
    case TypeNode::Kind::kString: return "string";
    case TypeNode::Kind::kStruct: return t.structure->name;
    case TypeNode::Kind::kSequence: return "sequence<" + type_label(*t.element) + ">";
    case TypeNode::Kind::kArray: return type_label(*t.element) + "[" + std::to_string(t.bound) + "]";
  }
  return "?";
}

bool needs_quotes(std::string_view s) {
  if (s.empty()) return true;
  static constexpr std::string_view kReserved[] = {"true", "false", "yes", "no", "null", "~",
                                                   "True", "False", "Yes", "No", "Null", "on",
                                                   "off"};
  for (auto r : kReserved) {
    if (s == r) return true;
  }
  if (std::isspace(static_cast<unsigned char>(s.front())) ||
      std::isspace(static_cast<unsigned char>(s.back()))) {
    return true;
  }
  if (std::string_view("-?:,[]{}#&*!|>'\"%@`0123456789.+").find(s.front()) !=
      std::string_view::npos) {
    return true;
  }
  return s.find(": ") != std::string_view::npos || s.find(" #") != std::string_view::npos ||
         s.find('\n') != std::string_view::npos;
}

std::string yaml_quote(std::string_view s) {
  if (!needs_quotes(s)) return std::string(s);
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += '\'';
    out += c;
  }
  return out + "'";
}

// `ros2 topic echo` layout: "key: value", nested structs indented by two, list items "- " at
// the indentation of their key.
class YamlVisitor : public Visitor {
 public:
  explicit YamlVisitor(const YamlOptions& o) : opt_(o) {}
  std::string out;

  void begin_struct(const StructDef&) override {
    if (depth_ > 0 && !pending_item_) out += '\n';
    indent_stack_.push_back(depth_ == 0 ? 0 : current_indent_ + (pending_item_ ? 0 : 2));
    ++depth_;
    first_field_ = true;
  }
  void field(const std::string& name) override {
    const int indent = indent_stack_.back();
    if (!(first_field_ && pending_item_)) out.append(static_cast<std::size_t>(indent), ' ');
    pending_item_ = false;
    first_field_ = false;
    out += name;
    out += ':';
    current_indent_ = indent;
  }
  void end_struct() override {
    indent_stack_.pop_back();
    --depth_;
    if (!indent_stack_.empty()) current_indent_ = indent_stack_.back();
  }
  bool begin_list(const TypeNode& list, std::size_t count) override {
    if (count == 0) {
      out += " []\n";
      pending_item_ = false;
      return false;
    }
    if (opt_.no_arrays) {
      out += " '<" + std::string(list.kind == TypeNode::Kind::kSequence ? "sequence" : "array") +
             " type: " + type_label(*list.element) + ", length: " + std::to_string(count) + ">'\n";
      pending_item_ = false;
      return false;
    }
    out += '\n';
    list_indent_.push_back(current_indent_);
    return true;
  }
  bool element(std::size_t index, std::size_t count) override {
    const int indent = list_indent_.back();
    if (opt_.truncate_length != 0 && index >= opt_.truncate_length) {
      if (index + 1 == count) {
        out.append(static_cast<std::size_t>(indent), ' ');
        out += "- '...'\n";
      }
      return false;
    }
    out.append(static_cast<std::size_t>(indent), ' ');
    out += "- ";
    pending_item_ = true;
    current_indent_ = indent + 2;
    return true;
  }
  void end_list(std::size_t) override {
    current_indent_ = list_indent_.back();
    list_indent_.pop_back();
    pending_item_ = false;
  }
  void scalar(const std::string& text, bool is_string) override {
    std::string t = text;
    if (is_string && opt_.truncate_length && t.size() > opt_.truncate_length) {
      t = t.substr(0, opt_.truncate_length) + "...";
    }
    if (!pending_item_) out += ' ';
    out += is_string ? yaml_quote(t) : t;
    out += '\n';
    pending_item_ = false;
  }

 private:
  const YamlOptions& opt_;
  std::vector<int> indent_stack_;
  std::vector<int> list_indent_;
  int depth_ = 0;
  int current_indent_ = 0;
  bool pending_item_ = false;
  bool first_field_ = true;
};

class JsonVisitor : public Visitor {
 public:
  std::string out;
  void begin_struct(const StructDef&) override {
    comma();
    out += '{';
    first_.push_back(true);
  }
  void field(const std::string& name) override {
    comma();
    out += '"' + name + "\":";
    suppress_comma_ = true;
  }
  void end_struct() override {
    out += '}';
    first_.pop_back();
  }
  bool begin_list(const TypeNode&, std::size_t) override {
    comma();
    out += '[';
    first_.push_back(true);
    return true;
  }
  bool element(std::size_t, std::size_t) override { return true; }
  void end_list(std::size_t) override {
    out += ']';
    first_.pop_back();
  }
  void scalar(const std::string& text, bool is_string) override {
    comma();
    if (!is_string) {
      out += text;
      return;
    }
    out += '"';
    for (unsigned char c : text) {
      if (c == '"' || c == '\\') {
        out += '\\';
        out += static_cast<char>(c);
      } else if (c < 0x20) {
        out += fmt::format("\\u{:04x}", c);
      } else {
        out += static_cast<char>(c);
      }
    }
    out += '"';
  }

 private:
  void comma() {
    if (suppress_comma_) {
      suppress_comma_ = false;
      return;
    }
    if (first_.empty()) return;
    if (!first_.back()) out += ',';
    first_.back() = false;
  }
  std::vector<bool> first_;
  bool suppress_comma_ = false;
};

Result<Reader, CdrError> open_payload(const std::uint8_t* data, std::size_t size) {
  if (size < kHeaderSize) {
    return fail(CdrError::kTruncated, "payload of {} bytes has no encapsulation header", size);
  }
  // Representation identifier: 0x0000 CDR_BE, 0x0001 CDR_LE (big-endian 16-bit field).
  if (data[0] != 0x00 || data[1] > 0x01) {
    return fail(CdrError::kBadEncapsulation,
                "encapsulation {:02x} {:02x} is not CDR (00 00 big endian, 00 01 little endian)",
                data[0], data[1]);
  }
  const bool little = data[1] == 0x01;
  const bool swap = little != (std::endian::native == std::endian::little);
  return Reader(data + kHeaderSize, size - kHeaderSize, swap);
}

}  // namespace

Result<void, CdrError> validate(const StructDef& def, const std::uint8_t* data, std::size_t size) {
  auto reader = open_payload(data, size);
  if (!reader) return std::unexpected(reader.error());
  Walker walker(*reader, nullptr);
  return walker.structure(def);
}

Result<void, CdrError> validate(std::string_view dds_type, const std::uint8_t* data,
                                std::size_t size) {
  auto def = find_struct(dds_type);
  if (!def) return fail(CdrError::kUnknownType, "{}", def.error().message);
  return validate(**def, data, size);
}

Result<std::string, CdrError> to_yaml(const StructDef& def, const std::uint8_t* data,
                                      std::size_t size, const YamlOptions& options) {
  auto reader = open_payload(data, size);
  if (!reader) return std::unexpected(reader.error());
  YamlVisitor visitor(options);
  Walker walker(*reader, &visitor);
  if (auto res = walker.structure(def); !res) return std::unexpected(res.error());
  return visitor.out;
}

Result<std::string, CdrError> to_json(const StructDef& def, const std::uint8_t* data,
                                      std::size_t size) {
  auto reader = open_payload(data, size);
  if (!reader) return std::unexpected(reader.error());
  JsonVisitor visitor;
  Walker walker(*reader, &visitor);
  walker.json_ = true;
  if (auto res = walker.structure(def); !res) return std::unexpected(res.error());
  return visitor.out;
}

}  // namespace vantage::idl
