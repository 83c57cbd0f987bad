#include <vantage/serialization/idl_schema.hpp>

#include <cctype>
#include <map>
#include <mutex>
#include <set>

#include <vantage/serialization/idl_registry.hpp>

namespace vantage::idl {

std::size_t primitive_size(Primitive p) {
  switch (p) {
    case Primitive::kBool:
    case Primitive::kOctet:
    case Primitive::kChar:
    case Primitive::kInt8:
    case Primitive::kUint8: return 1;
    case Primitive::kInt16:
    case Primitive::kUint16: return 2;
    case Primitive::kInt32:
    case Primitive::kUint32:
    case Primitive::kFloat32: return 4;
    case Primitive::kInt64:
    case Primitive::kUint64:
    case Primitive::kFloat64: return 8;
  }
  return 1;
}

std::string_view primitive_name(Primitive p) {
  switch (p) {
    case Primitive::kBool: return "boolean";
    case Primitive::kOctet: return "octet";
    case Primitive::kChar: return "char";
    case Primitive::kInt8: return "int8";
    case Primitive::kUint8: return "uint8";
    case Primitive::kInt16: return "int16";
    case Primitive::kUint16: return "uint16";
    case Primitive::kInt32: return "int32";
    case Primitive::kUint32: return "uint32";
    case Primitive::kInt64: return "int64";
    case Primitive::kUint64: return "uint64";
    case Primitive::kFloat32: return "float";
    case Primitive::kFloat64: return "double";
  }
  return "?";
}

namespace {

struct Token {
  enum class Kind { kIdent, kNumber, kString, kPunct, kEnd } kind = Kind::kEnd;
  std::string text;
  int line = 0;
};

class Lexer {
 public:
  explicit Lexer(std::string_view text) : s_(text) {}

  // Preprocessor lines are handed out whole as punctuation "#" tokens with the directive text.
  Token next() {
    skip_space_and_comments();
    Token t;
    t.line = line_;
    if (pos_ >= s_.size()) return t;
    const char c = s_[pos_];
    if (c == '#') {
      const std::size_t end = s_.find('\n', pos_);
      t.kind = Token::Kind::kPunct;
      t.text = std::string(s_.substr(pos_, end == std::string_view::npos ? end : end - pos_));
      pos_ = end == std::string_view::npos ? s_.size() : end;
      return t;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t start = pos_;
      while (pos_ < s_.size() &&
             (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_')) {
        ++pos_;
      }
      t.kind = Token::Kind::kIdent;
      t.text = std::string(s_.substr(start, pos_ - start));
      return t;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) ||
        ((c == '-' || c == '.') && pos_ + 1 < s_.size() &&
         std::isdigit(static_cast<unsigned char>(s_[pos_ + 1])))) {
      const std::size_t start = pos_++;
      while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) ||
                                  s_[pos_] == '.' || s_[pos_] == '+' || s_[pos_] == '-')) {
        ++pos_;
      }
      t.kind = Token::Kind::kNumber;
      t.text = std::string(s_.substr(start, pos_ - start));
      return t;
    }
    if (c == '"') {
      const std::size_t start = ++pos_;
      while (pos_ < s_.size() && s_[pos_] != '"') {
        if (s_[pos_] == '\\') ++pos_;
        if (pos_ < s_.size() && s_[pos_] == '\n') ++line_;
        ++pos_;
      }
      t.kind = Token::Kind::kString;
      t.text = std::string(s_.substr(start, pos_ - start));
      ++pos_;
      return t;
    }
    if (c == ':' && pos_ + 1 < s_.size() && s_[pos_ + 1] == ':') {
      pos_ += 2;
      t.kind = Token::Kind::kPunct;
      t.text = "::";
      return t;
    }
    ++pos_;
    t.kind = Token::Kind::kPunct;
    t.text = std::string(1, c);
    return t;
  }

 private:
  void skip_space_and_comments() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else if (s_.substr(pos_, 2) == "//") {
        while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
      } else if (s_.substr(pos_, 2) == "/*") {
        const std::size_t end = s_.find("*/", pos_ + 2);
        for (std::size_t i = pos_; i < std::min(end, s_.size()); ++i) line_ += s_[i] == '\n';
        pos_ = end == std::string_view::npos ? s_.size() : end + 2;
      } else {
        return;
      }
    }
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

struct Schema {
  std::mutex mutex;
  std::set<std::string, std::less<>> parsed_paths;
  std::map<std::string, std::unique_ptr<StructDef>, std::less<>> structs;
  std::map<std::string, std::shared_ptr<const TypeNode>, std::less<>> typedefs;
  std::set<std::string, std::less<>> enums;
};

Schema& schema() {
  static Schema s;
  return s;
}

const std::map<std::string_view, Primitive>& primitive_names() {
  static const std::map<std::string_view, Primitive> names = {
      {"boolean", Primitive::kBool},   {"octet", Primitive::kOctet},
      {"char", Primitive::kChar},      {"int8", Primitive::kInt8},
      {"uint8", Primitive::kUint8},    {"int16", Primitive::kInt16},
      {"uint16", Primitive::kUint16},  {"int32", Primitive::kInt32},
      {"uint32", Primitive::kUint32},  {"int64", Primitive::kInt64},
      {"uint64", Primitive::kUint64},  {"float", Primitive::kFloat32},
      {"double", Primitive::kFloat64}, {"short", Primitive::kInt16},
      {"long", Primitive::kInt32},     {"wchar", Primitive::kUint16},
  };
  return names;
}

// Parses one IDL text into the schema (caller holds the schema mutex).
class Parser {
 public:
  Parser(Schema& schema, std::string path, std::string_view text)
      : schema_(schema), path_(std::move(path)), lexer_(text) {
    advance();
  }

  Result<void, SchemaError> parse() {
    while (tok_.kind != Token::Kind::kEnd) {
      if (auto r = definition(); !r) return r;
    }
    return {};
  }

 private:
  void advance() { tok_ = lexer_.next(); }
  bool is(std::string_view text) const { return tok_.text == text && tok_.kind != Token::Kind::kString; }
  Result<void, SchemaError> error(std::string_view what) const {
    return fail(SchemaError::kParse, "{}.idl:{}: {} (at '{}')", path_, tok_.line, what, tok_.text);
  }
  Result<void, SchemaError> expect(std::string_view text) {
    if (!is(text)) return error(fmt::format("expected '{}'", text));
    advance();
    return {};
  }
  std::string scope_prefix() const {
    std::string s;
    for (const auto& m : scope_) s += m + "::";
    return s;
  }

  // Skips annotations; the value of a @default(value=...) is kept in `default_value`.
  void skip_annotations(std::string* default_value = nullptr) {
    while (is("@")) {
      advance();
      const bool is_default = tok_.kind == Token::Kind::kIdent && tok_.text == "default";
      if (tok_.kind == Token::Kind::kIdent) advance();
      if (!is("(")) continue;
      int depth = 0;
      std::string previous, before_previous;
      do {
        if (is("(")) ++depth;
        if (is(")")) --depth;
        if (is_default && default_value != nullptr && before_previous == "value" && previous == "=") {
          *default_value = tok_.text;
        }
        before_previous = previous;
        previous = tok_.text;
        advance();
      } while (depth > 0 && tok_.kind != Token::Kind::kEnd);
    }
  }


  Result<void, SchemaError> definition() {
    skip_annotations();
    if (tok_.kind == Token::Kind::kPunct && tok_.text.starts_with("#")) return directive();
    if (is(";")) {
      advance();
      return {};
    }
    if (is("module")) return module();
    if (is("struct")) return structure();
    if (is("const")) return skip_to_semicolon();
    if (is("typedef")) return type_definition();
    if (is("enum")) return enumeration();
    return error("unsupported IDL definition");
  }

  Result<void, SchemaError> directive() {
    const std::string line = tok_.text;
    advance();
    if (line.starts_with("#include")) {
      const auto open = line.find('"');
      const auto close = line.rfind('"');
      if (open == std::string::npos || close <= open) return error("malformed #include");
      std::string included = line.substr(open + 1, close - open - 1);
      if (included.ends_with(".idl")) included.resize(included.size() - 4);
      return include(included);
    }
    return {};  // include guards and pragmas carry no types
  }

  Result<void, SchemaError> include(const std::string& path) {
    if (schema_.parsed_paths.contains(path)) return {};
    auto text = find_idl_source(path);
    if (!text) {
      return fail(SchemaError::kUnknownType, "{}.idl includes '{}', which is not registered", path_,
                  path);
    }
    schema_.parsed_paths.emplace(path);
    return Parser(schema_, path, *text).parse();
  }

  Result<void, SchemaError> module() {
    advance();
    if (tok_.kind != Token::Kind::kIdent) return error("expected a module name");
    scope_.push_back(tok_.text);
    advance();
    if (auto r = expect("{"); !r) return r;
    while (!is("}")) {
      if (tok_.kind == Token::Kind::kEnd) return error("unterminated module");
      if (auto r = definition(); !r) return r;
    }
    advance();
    scope_.pop_back();
    return expect(";");
  }

  Result<void, SchemaError> skip_to_semicolon() {
    while (!is(";")) {
      if (tok_.kind == Token::Kind::kEnd) return error("missing ';'");
      advance();
    }
    advance();
    return {};
  }

  Result<void, SchemaError> enumeration() {
    advance();
    const std::string name = scope_prefix() + tok_.text;
    schema_.enums.emplace(name);
    return skip_to_semicolon();
  }

  Result<void, SchemaError> type_definition() {
    advance();
    auto type = type_spec();
    if (!type) return std::unexpected(type.error());
    if (tok_.kind != Token::Kind::kIdent) return error("expected a typedef name");
    const std::string name = scope_prefix() + tok_.text;
    advance();
    auto full = array_dims(*type);
    if (!full) return std::unexpected(full.error());
    schema_.typedefs[name] = *full;
    return expect(";");
  }

  Result<void, SchemaError> structure() {
    advance();
    if (tok_.kind != Token::Kind::kIdent) return error("expected a struct name");
    const std::string name = scope_prefix() + tok_.text;
    advance();
    if (is(";")) {  // forward declaration
      advance();
      return {};
    }
    if (auto r = expect("{"); !r) return r;
    auto def = std::make_unique<StructDef>();
    def->name = name;
    while (!is("}")) {
      if (tok_.kind == Token::Kind::kEnd) return error("unterminated struct");
      std::string default_value;
      skip_annotations(&default_value);
      if (is("}")) break;
      auto type = type_spec();
      if (!type) return std::unexpected(type.error());
      while (true) {
        if (tok_.kind != Token::Kind::kIdent) return error("expected a member name");
        Field field;
        field.name = tok_.text;
        field.default_value = default_value;
        advance();
        auto full = array_dims(*type);
        if (!full) return std::unexpected(full.error());
        field.type = *full;
        def->fields.push_back(std::move(field));
        if (!is(",")) break;
        advance();
      }
      if (auto r = expect(";"); !r) return r;
    }
    advance();
    schema_.structs[name] = std::move(def);
    return expect(";");
  }

  Result<std::shared_ptr<const TypeNode>, SchemaError> array_dims(
      std::shared_ptr<const TypeNode> element) {
    std::vector<std::size_t> dims;
    while (is("[")) {
      advance();
      if (tok_.kind != Token::Kind::kNumber) return fail_here("expected an array length");
      dims.push_back(std::stoul(tok_.text));
      advance();
      if (!is("]")) return fail_here("expected ']'");
      advance();
    }
    // a[2][3] is an array of 2 arrays of 3: wrap from the innermost dimension out.
    for (auto it = dims.rbegin(); it != dims.rend(); ++it) {
      auto node = std::make_shared<TypeNode>();
      node->kind = TypeNode::Kind::kArray;
      node->bound = *it;
      node->element = element;
      element = node;
    }
    return element;
  }

  Result<std::shared_ptr<const TypeNode>, SchemaError> fail_here(std::string_view what) {
    auto e = error(what);
    return std::unexpected(e.error());
  }

  Result<std::size_t, SchemaError> optional_bound() {
    if (!is("<")) return std::size_t{0};
    advance();
    if (tok_.kind != Token::Kind::kNumber) return std::unexpected(error("expected a bound").error());
    const std::size_t bound = std::stoul(tok_.text);
    advance();
    if (!is(">")) return std::unexpected(error("expected '>'").error());
    advance();
    return bound;
  }

  Result<std::shared_ptr<const TypeNode>, SchemaError> type_spec() {
    auto node = std::make_shared<TypeNode>();
    if (is("sequence")) {
      advance();
      if (!is("<")) return fail_here("expected '<'");
      advance();
      auto element = type_spec();
      if (!element) return element;
      node->kind = TypeNode::Kind::kSequence;
      node->element = *element;
      if (is(",")) {
        advance();
        if (tok_.kind != Token::Kind::kNumber) return fail_here("expected a sequence bound");
        node->bound = std::stoul(tok_.text);
        advance();
      }
      if (!is(">")) return fail_here("expected '>'");
      advance();
      return node;
    }
    if (is("string") || is("wstring")) {
      advance();
      auto bound = optional_bound();
      if (!bound) return std::unexpected(bound.error());
      node->kind = TypeNode::Kind::kString;
      node->bound = *bound;
      return node;
    }
    if (is("unsigned")) {
      advance();
      const std::string base = tok_.text;
      advance();
      node->primitive = base == "short" ? Primitive::kUint16 : Primitive::kUint32;
      if (base == "long" && is("long")) {
        advance();
        node->primitive = Primitive::kUint64;
      }
      return node;
    }
    if (is("long")) {
      advance();
      node->primitive = Primitive::kInt32;
      if (is("long")) {
        advance();
        node->primitive = Primitive::kInt64;
      } else if (is("double")) {
        advance();
        node->primitive = Primitive::kFloat64;
      }
      return node;
    }
    const auto& prims = primitive_names();
    if (auto it = prims.find(tok_.text); it != prims.end()) {
      node->primitive = it->second;
      advance();
      return node;
    }
    // A scoped name: a struct, a typedef or an enum, resolved from the innermost scope out.
    std::string name;
    if (is("::")) advance();
    while (tok_.kind == Token::Kind::kIdent) {
      name += tok_.text;
      advance();
      if (!is("::")) break;
      name += "::";
      advance();
    }
    if (name.empty()) return fail_here("expected a type");
    for (int depth = static_cast<int>(scope_.size()); depth >= 0; --depth) {
      std::string candidate;
      for (int i = 0; i < depth; ++i) candidate += scope_[static_cast<std::size_t>(i)] + "::";
      candidate += name;
      if (auto s = schema_.structs.find(candidate); s != schema_.structs.end()) {
        node->kind = TypeNode::Kind::kStruct;
        node->structure = s->second.get();
        return node;
      }
      if (auto t = schema_.typedefs.find(candidate); t != schema_.typedefs.end()) return t->second;
      if (schema_.enums.contains(candidate)) {
        node->primitive = Primitive::kUint32;
        return node;
      }
    }
    return fail(SchemaError::kUnknownType, "{}.idl:{}: unknown type '{}'", path_, tok_.line, name);
  }

  Schema& schema_;
  std::string path_;
  Lexer lexer_;
  Token tok_;
  std::vector<std::string> scope_;
};

bool bounded(const TypeNode& t) {
  switch (t.kind) {
    case TypeNode::Kind::kPrimitive: return true;
    case TypeNode::Kind::kString: return t.bound != 0;
    case TypeNode::Kind::kSequence: return t.bound != 0 && bounded(*t.element);
    case TypeNode::Kind::kArray: return bounded(*t.element);
    case TypeNode::Kind::kStruct: return is_bounded(*t.structure);
  }
  return false;
}

}  // namespace

std::string idl_path_of(std::string_view dds_type) {
  // "pkg::msg::dds_::Type_" -> "pkg/msg/Type"; services "pkg::srv::dds_::Type_Request_" ->
  // "pkg/srv/Type".
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t sep = dds_type.find("::", start);
    parts.emplace_back(dds_type.substr(start, sep == std::string_view::npos ? sep : sep - start));
    if (sep == std::string_view::npos) break;
    start = sep + 2;
  }
  if (parts.size() != 4 || parts[2] != "dds_" || !parts[3].ends_with("_")) return {};
  std::string type = parts[3].substr(0, parts[3].size() - 1);
  if (parts[1] == "srv") {
    for (std::string_view suffix : {"_Request", "_Response"}) {
      if (type.ends_with(suffix)) type.resize(type.size() - suffix.size());
    }
  }
  return parts[0] + "/" + parts[1] + "/" + type;
}

Result<void, SchemaError> parse_idl(std::string_view path, std::string_view text) {
  Schema& s = schema();
  std::lock_guard lock(s.mutex);
  if (s.parsed_paths.contains(path)) return {};
  s.parsed_paths.emplace(path);
  return Parser(s, std::string(path), text).parse();
}

Result<const StructDef*, SchemaError> find_struct(std::string_view dds_type) {
  Schema& s = schema();
  {
    std::lock_guard lock(s.mutex);
    if (auto it = s.structs.find(dds_type); it != s.structs.end()) return it->second.get();
  }
  const std::string path = idl_path_of(dds_type);
  auto text = path.empty() ? std::nullopt : find_idl_source(path);
  if (!text) {
    return fail(SchemaError::kUnknownType, "no IDL is registered for type '{}'", dds_type);
  }
  if (auto r = parse_idl(path, *text); !r) return std::unexpected(r.error());
  std::lock_guard lock(s.mutex);
  if (auto it = s.structs.find(dds_type); it != s.structs.end()) return it->second.get();
  return fail(SchemaError::kUnknownType, "{}.idl does not define '{}'", path, dds_type);
}

bool is_bounded(const StructDef& def) {
  for (const Field& f : def.fields) {
    if (!bounded(*f.type)) return false;
  }
  return true;
}

}  // namespace vantage::idl
