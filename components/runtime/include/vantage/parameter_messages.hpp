#pragma once
// Conversions between parameter values and rcl_interfaces messages (parameter services,
// component loading requests).

#include <rcl_interfaces/msg/parameter.hpp>
#include <rcl_interfaces/msg/parameter_descriptor.hpp>
#include <rcl_interfaces/msg/parameter_value.hpp>

#include <vantage/parameters.hpp>

namespace vantage {

rcl_interfaces::msg::ParameterValue to_message(const ParameterValue& value);
ParameterValue from_message(const rcl_interfaces::msg::ParameterValue& value);
rcl_interfaces::msg::ParameterDescriptor to_message(const std::string& name, ParameterType type,
                                                    const ParameterDescriptor& descriptor);

}  // namespace vantage
