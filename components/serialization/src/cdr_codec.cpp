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

std::string python_float(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}
std::string python_float(float v) {
  if (std::isnan(v) || std::isinf(v)) return python_float(static_cast<double>(v));
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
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

std::string quote(std::string_view s) {
  if (!needs_quotes(s)) return std::string(s);
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += '\'';
    out += c;
  }
  return out + "'";
}

std::string type_label(const TypeNode& t) {
  switch (t.kind) {
    case TypeNode::Kind::kPrimitive: return std::string(primitive_name(t.primitive));
    case TypeNode::Kind::kString: return "string";
    case TypeNode::Kind::kStruct: {
      std::string n = t.structure->name;
      return n;
    }
    case TypeNode::Kind::kSequence: return "sequence<" + type_label(*t.element) + ">";
    case TypeNode::Kind::kArray: return type_label(*t.element) + "[" + std::to_string(t.bound) + "]";
  }
  return "?";
}

class Walker {
 public:
  Walker(Reader& reader, std::string* out, const YamlOptions& options)
      : r_(reader), out_(out), opt_(options) {}

  Result<void, CdrError> structure(const StructDef& def, int indent, bool inline_first) {
    for (const Field& f : def.fields) {
      path_.push_back(f.name);
      if (out_) {
        if (!inline_first) out_->append(static_cast<std::size_t>(indent), ' ');
        inline_first = false;
        *out_ += f.name;
        *out_ += ':';
      }
      if (auto res = value(*f.type, indent); !res) return res;
      path_.pop_back();
    }
    return {};
  }

 private:
  Result<void, CdrError> truncated() const {
    return fail(CdrError::kTruncated, "field '{}' runs past the end of the payload", field_path());
  }
  std::string field_path() const {
    return fmt::format("{}", fmt::join(path_, "."));
  }

  Result<std::string, CdrError> primitive(Primitive p) {
    auto value_of = [&]<typename T>(T v) -> Result<std::string, CdrError> {
      if (!r_.read(v)) return std::unexpected(truncated().error());
      if constexpr (std::is_floating_point_v<T>) {
        return python_float(v);
      } else {
        return fmt::format("{}", static_cast<std::conditional_t<sizeof(T) == 1, int, T>>(v));
      }
    };
    switch (p) {
      case Primitive::kBool: {
        auto v = value_of(std::uint8_t{});
        if (!v) return v;
        return std::string(*v == "0" ? "false" : "true");
      }
      case Primitive::kOctet:
      case Primitive::kUint8:
      case Primitive::kChar: return value_of(std::uint8_t{});
      case Primitive::kInt8: return value_of(std::int8_t{});
      case Primitive::kInt16: return value_of(std::int16_t{});
      case Primitive::kUint16: return value_of(std::uint16_t{});
      case Primitive::kInt32: return value_of(std::int32_t{});
      case Primitive::kUint32: return value_of(std::uint32_t{});
      case Primitive::kInt64: return value_of(std::int64_t{});
      case Primitive::kUint64: return value_of(std::uint64_t{});
      case Primitive::kFloat32: return value_of(float{});
      case Primitive::kFloat64: return value_of(double{});
    }
    return std::string();
  }

  Result<std::string, CdrError> string(std::size_t bound) {
    std::uint32_t length = 0;
    if (!r_.read(length)) return std::unexpected(truncated().error());
    if (length > r_.remaining()) {
      return fail(CdrError::kBadLength, "string '{}' claims {} bytes, {} remain", field_path(),
                  length, r_.remaining());
    }
    const std::size_t chars = length > 0 ? length - 1 : 0;
    if (bound != 0 && chars > bound) {
      return fail(CdrError::kBadLength, "string '{}' of {} chars exceeds its bound {}",
                  field_path(), chars, bound);
    }
    std::string s;
    if (out_) {
      s.assign(reinterpret_cast<const char*>(r_.here()), chars);
      if (auto nul = s.find('\0'); nul != std::string::npos) s.resize(nul);
    }
    r_.skip(length);
    return s;
  }

  void put(std::string_view text) {
    if (out_) {
      *out_ += text;
      *out_ += '\n';
    }
  }

  // Writes the value after "key:" (or after "- " when inline_item).
  Result<void, CdrError> value(const TypeNode& t, int indent, bool inline_item = false) {
    const std::string sep = inline_item ? "" : " ";
    switch (t.kind) {
      case TypeNode::Kind::kPrimitive: {
        auto v = primitive(t.primitive);
        if (!v) return std::unexpected(v.error());
        if (out_) put(sep + *v);
        return {};
      }
      case TypeNode::Kind::kString: {
        auto s = string(t.bound);
        if (!s) return std::unexpected(s.error());
        if (out_) {
          std::string text = *s;
          if (opt_.truncate_length && text.size() > opt_.truncate_length) {
            text = text.substr(0, opt_.truncate_length) + "...";
          }
          put(sep + quote(text));
        }
        return {};
      }
      case TypeNode::Kind::kStruct:
        if (out_ && !inline_item) *out_ += '\n';
        return structure(*t.structure, inline_item ? indent : indent + 2, inline_item);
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
        return elements(t, count, indent, sep);
      }
    }
    return {};
  }

  Result<void, CdrError> elements(const TypeNode& t, std::size_t count, int indent,
                                  const std::string& sep) {
    const TypeNode& e = *t.element;
    if (out_ && count == 0) {
      put(sep + "[]");
      return {};
    }
    if (out_ && opt_.no_arrays) {
      put(sep + "'<" + std::string(t.kind == TypeNode::Kind::kSequence ? "sequence" : "array") +
          " type: " + type_label(e) + ", length: " + std::to_string(count) + ">'");
      std::string* saved = out_;
      out_ = nullptr;
      auto res = elements(t, count, indent, sep);
      out_ = saved;
      return res;
    }
    if (!out_ && e.kind == TypeNode::Kind::kPrimitive) {
      const std::size_t size = primitive_size(e.primitive);
      if (count == 0) return {};
      if (!r_.align(size) || !r_.skip(count * size)) return truncated();
      return {};
    }
    if (out_) *out_ += '\n';
    for (std::size_t i = 0; i < count; ++i) {
      const bool shown = out_ && (opt_.truncate_length == 0 || i < opt_.truncate_length);
      std::string* saved = out_;
      if (!shown) out_ = nullptr;
      if (out_) {
        out_->append(static_cast<std::size_t>(indent), ' ');
        *out_ += "- ";
      }
      auto res = value(e, indent + 2, true);
      out_ = saved;
      if (!res) return res;
      if (saved && !shown && i + 1 == count) {
        out_->append(static_cast<std::size_t>(indent), ' ');
        *out_ += "- '...'\n";
      }
    }
    return {};
  }

  Reader& r_;
  std::string* out_;
  const YamlOptions& opt_;
  std::vector<std::string> path_;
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
  YamlOptions options;
  Walker walker(*reader, nullptr, options);
  return walker.structure(def, 0, false);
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
  std::string out;
  Walker walker(*reader, &out, options);
  if (auto res = walker.structure(def, 0, false); !res) return std::unexpected(res.error());
  return out;
}

}  // namespace vantage::idl
