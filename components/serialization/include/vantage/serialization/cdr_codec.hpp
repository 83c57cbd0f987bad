#pragma once
// Walks a serialized sample (encapsulation header + XCDR1) against its schema: validation of
// every length against the payload, and decoding to YAML in the style of `ros2 topic echo`.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <vantage/base/result.hpp>
#include <vantage/serialization/idl_schema.hpp>

namespace YAML {
class Node;
}

namespace vantage::idl {

enum class CdrError {
  kBadEncapsulation,  ///< not CDR_LE / CDR_BE
  kTruncated,         ///< a field runs past the end of the payload
  kBadLength,         ///< a string or sequence length exceeds its bound or the payload
  kUnknownType,       ///< the schema is not known
  kBadValue,          ///< (encoding) a value does not fit its field
};

/// Checks that the payload is a well-formed sample of `def`; the message names the field.
Result<void, CdrError> validate(const StructDef& def, const std::uint8_t* data, std::size_t size);
/// Validation by DDS type name (schema looked up in the registry).
Result<void, CdrError> validate(std::string_view dds_type, const std::uint8_t* data,
                                std::size_t size);

struct YamlOptions {
  std::size_t truncate_length = 128;  ///< longer arrays and strings are cut ("..."); 0 = never
  bool no_arrays = false;             ///< print arrays as "<sequence type: T, length: N>"
};

/// Decodes a sample to YAML text (without the trailing "---").
Result<std::string, CdrError> to_yaml(const StructDef& def, const std::uint8_t* data,
                                      std::size_t size, const YamlOptions& options = {});

/// Decodes a sample to JSON: structs as objects, sequences and arrays as lists, 64-bit
/// integers as strings (JSON numbers cannot hold them), floats in their shortest exact form.
Result<std::string, CdrError> to_json(const StructDef& def, const std::uint8_t* data,
                                      std::size_t size);

/// Encodes a sample from YAML (`ros2 topic pub` style: "{linear: {x: 0.5}, angular: {z: 0.1}}").
/// Fields left out take their IDL default (or zero, empty); unknown keys and values that do not
/// fit their field are errors naming the field.
Result<std::vector<std::uint8_t>, CdrError> from_yaml(const StructDef& def, const YAML::Node& value);

}  // namespace vantage::idl
