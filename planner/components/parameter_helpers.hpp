#pragma once
// Declaring typed, described, range-checked parameters in one line each (the planner's
// components declare several dozen).

#include <cstdint>
#include <string>

#include <vantage/node.hpp>

namespace vantage::planner::components {

inline double declare_double(Node& node, const std::string& name, double default_value, double from,
                             double to, std::string description) {
  ParameterDescriptor d;
  d.description = std::move(description);
  d.floating_point_range = FloatingPointRange{from, to, 0.0};
  return node.declare_parameter<double>(name, default_value, d);
}

inline int declare_int(Node& node, const std::string& name, int default_value, std::int64_t from,
                       std::int64_t to, std::string description) {
  ParameterDescriptor d;
  d.description = std::move(description);
  d.integer_range = IntegerRange{from, to, 1};
  return node.declare_parameter<int>(name, default_value, d);
}

inline bool declare_bool(Node& node, const std::string& name, bool default_value,
                         std::string description) {
  ParameterDescriptor d;
  d.description = std::move(description);
  return node.declare_parameter<bool>(name, default_value, d);
}

inline std::string declare_string(Node& node, const std::string& name,
                                  const std::string& default_value, std::string description) {
  ParameterDescriptor d;
  d.description = std::move(description);
  return node.declare_parameter<std::string>(name, default_value, d);
}

}  // namespace vantage::planner::components
