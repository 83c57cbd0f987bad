#include <vantage/parameter_messages.hpp>

namespace vantage {

rcl_interfaces::msg::ParameterValue to_message(const ParameterValue& value) {
  rcl_interfaces::msg::ParameterValue m;
  m.type(static_cast<std::uint8_t>(value.type()));
  std::visit(
      [&m](const auto& v) {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, bool>) m.bool_value(v);
        if constexpr (std::is_same_v<V, std::int64_t>) m.integer_value(v);
        if constexpr (std::is_same_v<V, double>) m.double_value(v);
        if constexpr (std::is_same_v<V, std::string>) m.string_value(v);
        if constexpr (std::is_same_v<V, std::vector<std::uint8_t>>) m.byte_array_value(v);
        if constexpr (std::is_same_v<V, std::vector<bool>>) m.bool_array_value(v);
        if constexpr (std::is_same_v<V, std::vector<std::int64_t>>) m.integer_array_value(v);
        if constexpr (std::is_same_v<V, std::vector<double>>) m.double_array_value(v);
        if constexpr (std::is_same_v<V, std::vector<std::string>>) m.string_array_value(v);
      },
      value.storage());
  return m;
}

ParameterValue from_message(const rcl_interfaces::msg::ParameterValue& m) {
  switch (static_cast<ParameterType>(m.type())) {
    case ParameterType::kBool: return ParameterValue(m.bool_value());
    case ParameterType::kInteger: return ParameterValue(m.integer_value());
    case ParameterType::kDouble: return ParameterValue(m.double_value());
    case ParameterType::kString: return ParameterValue(m.string_value());
    case ParameterType::kByteArray: return ParameterValue(m.byte_array_value());
    case ParameterType::kBoolArray: return ParameterValue(m.bool_array_value());
    case ParameterType::kIntegerArray: return ParameterValue(m.integer_array_value());
    case ParameterType::kDoubleArray: return ParameterValue(m.double_array_value());
    case ParameterType::kStringArray: return ParameterValue(m.string_array_value());
    case ParameterType::kNotSet: break;
  }
  return ParameterValue();
}

rcl_interfaces::msg::ParameterDescriptor to_message(const std::string& name, ParameterType type,
                                                    const ParameterDescriptor& d) {
  rcl_interfaces::msg::ParameterDescriptor m;
  m.name(name);
  m.type(static_cast<std::uint8_t>(type));
  m.description(d.description);
  m.additional_constraints(d.additional_constraints);
  m.read_only(d.read_only);
  if (d.floating_point_range) {
    rcl_interfaces::msg::FloatingPointRange r;
    r.from_value(d.floating_point_range->from);
    r.to_value(d.floating_point_range->to);
    r.step(d.floating_point_range->step);
    m.floating_point_range().push_back(r);
  }
  if (d.integer_range) {
    rcl_interfaces::msg::IntegerRange r;
    r.from_value(d.integer_range->from);
    r.to_value(d.integer_range->to);
    r.step(d.integer_range->step);
    m.integer_range().push_back(r);
  }
  return m;
}

}  // namespace vantage
