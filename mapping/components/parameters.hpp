#pragma once
// Declaring the parameters of the mapping components: each with a description and, for
// numbers, the range the container checks before the component sees the value.

#include <cstdint>
#include <string>

#include <vantage/node.hpp>

namespace vantage::mapping::detail {

inline double declare_double(Node& node, const std::string& name, double value, double from,
                             double to, std::string description) {
  ParameterDescriptor d;
  d.description = std::move(description);
  d.floating_point_range = FloatingPointRange{from, to, 0.0};
  return node.declare_parameter<double>(name, value, d);
}

inline std::int64_t declare_int(Node& node, const std::string& name, std::int64_t value,
                                std::int64_t from, std::int64_t to, std::string description) {
  ParameterDescriptor d;
  d.description = std::move(description);
  d.integer_range = IntegerRange{from, to, 0};
  return node.declare_parameter<std::int64_t>(name, value, d);
}

inline bool declare_bool(Node& node, const std::string& name, bool value, std::string description) {
  ParameterDescriptor d;
  d.description = std::move(description);
  return node.declare_parameter<bool>(name, value, d);
}

inline std::string declare_string(Node& node, const std::string& name, const std::string& value,
                                  std::string description) {
  ParameterDescriptor d;
  d.description = std::move(description);
  return node.declare_parameter<std::string>(name, value, d);
}

}  // namespace vantage::mapping::detail
