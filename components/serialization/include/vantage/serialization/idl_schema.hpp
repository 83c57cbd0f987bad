#pragma once
// A parsed IDL schema: the structs of the registered interface types, with enough detail to walk
// their XCDR1 encoding (primitives, strings, sequences, arrays, nested structs).

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <vantage/base/result.hpp>

namespace vantage::idl {

enum class Primitive {
  kBool, kOctet, kChar, kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kInt64, kUint64,
  kFloat32, kFloat64,
};
/// Size (and CDR alignment) of a primitive, bytes.
std::size_t primitive_size(Primitive p);
std::string_view primitive_name(Primitive p);

struct StructDef;

struct TypeNode {
  enum class Kind { kPrimitive, kString, kStruct, kSequence, kArray };
  Kind kind = Kind::kPrimitive;
  Primitive primitive = Primitive::kUint8;
  std::size_t bound = 0;                 ///< string/sequence bound (0 = unbounded); array length
  const StructDef* structure = nullptr;  ///< kStruct
  std::shared_ptr<const TypeNode> element;  ///< kSequence, kArray
};

struct Field {
  std::string name;
  std::shared_ptr<const TypeNode> type;
  std::string default_value;  ///< from @default(value=...), as written; empty when none
};

struct StructDef {
  std::string name;  ///< fully scoped: "sensor_msgs::msg::dds_::LaserScan_"
  std::vector<Field> fields;
};

enum class SchemaError { kUnknownType, kParse };

/// Parses the registered IDL needed for a DDS type name (cached; thread safe) and returns its
/// struct definition.
Result<const StructDef*, SchemaError> find_struct(std::string_view dds_type);

/// Parses IDL text (and what it includes, from the registry) into the shared schema.
Result<void, SchemaError> parse_idl(std::string_view path, std::string_view text);

/// True when no unbounded string or sequence occurs anywhere in the struct.
bool is_bounded(const StructDef& def);

/// The IDL path ("pkg/msg/Type") that defines a DDS type name ("pkg::msg::dds_::Type_").
std::string idl_path_of(std::string_view dds_type);

}  // namespace vantage::idl
