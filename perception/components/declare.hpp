#pragma once
// Parameter declaration with a description and a range, for the perception components.

#include <cstdint>
#include <limits>
#include <string>

#include <vantage/node.hpp>

namespace vantage::perception::detail {

inline double declare_double(Node& node, const std::string& name, double value, double from,
                             double to, const std::string& description) {
  ParameterDescriptor d;
  d.description = description;
  d.floating_point_range = FloatingPointRange{from, to, 0.0};
  return node.declare_parameter<double>(name, value, d);
}

inline std::int64_t declare_integer(Node& node, const std::string& name, std::int64_t value,
                                    std::int64_t from, std::int64_t to,
                                    const std::string& description) {
  ParameterDescriptor d;
  d.description = description;
  d.integer_range = IntegerRange{from, to, 0};
  return node.declare_parameter<std::int64_t>(name, value, d);
}

inline int declare_int(Node& node, const std::string& name, int value, int from, int to,
                       const std::string& description) {
  return static_cast<int>(declare_integer(node, name, value, from, to, description));
}

template <typename T>
T declare_plain(Node& node, const std::string& name, const T& value,
                const std::string& description) {
  ParameterDescriptor d;
  d.description = description;
  return node.declare_parameter<T>(name, value, d);
}

inline constexpr double kInf = std::numeric_limits<double>::max();

}  // namespace vantage::perception::detail
