# Writes, at configure time, the ROS-style headers and the type-support sources of the IDL types.
# Both depend only on the type lists and the IDL text, not on fastddsgen's output.

# rosidl's CamelCase -> snake_case rule (LaserScan -> laser_scan, Detection2DArray ->
# detection2_d_array, TFMessage -> tf_message).
function(vantage_snake_case name out_var)
  string(REGEX REPLACE "(.)([A-Z][a-z]+)" "\\1_\\2" s "${name}")
  string(REGEX REPLACE "([a-z0-9])([A-Z])" "\\1_\\2" s "${s}")
  string(TOLOWER "${s}" s)
  set(${out_var} "${s}" PARENT_SCOPE)
endfunction()

function(_vantage_write_if_changed path content)
  if(EXISTS "${path}")
    file(READ "${path}" old)
    if(old STREQUAL content)
      return()
    endif()
  endif()
  file(WRITE "${path}" "${content}")
endfunction()

# Traits and alias for one DDS struct `dds_name` (e.g. LaserScan_) of package `pkg`/`kind`.
function(_vantage_traits_text pkg kind ros_name dds_name cxx_type out_var)
  set(${out_var} "template <>
struct MessageTraits<${cxx_type}> {
  static constexpr std::string_view kRosType = \"${pkg}/${kind}/${ros_name}\";
  static constexpr std::string_view kDdsType = \"${pkg}::${kind}::dds_::${dds_name}\";
  static const TypeOps& ops();
};
" PARENT_SCOPE)
endfunction()

function(_vantage_ops_text pkg kind cxx_type out_var)
  set(${out_var} "const TypeOps& MessageTraits<${cxx_type}>::ops() {
  static const TypeOps ops = make_cdr_type_ops<${cxx_type}>(
      MessageTraits<${cxx_type}>::kRosType, MessageTraits<${cxx_type}>::kDdsType);
  return ops;
}
" PARENT_SCOPE)
endfunction()

# vantage_write_type_support(<pkg> <msg|srv> <types> <out_var>): headers for every type and one
# source defining their TypeOps and registering their IDL text; the source path goes to out_var.
function(vantage_write_type_support pkg kind types out_var)
  set(gen ${PROJECT_BINARY_DIR}/idl_gen)
  set(includes "")
  set(definitions "")
  set(sources "")
  foreach(type IN LISTS types)
    vantage_snake_case(${type} snake)
    set(header "${gen}/include/${pkg}/${kind}/${snake}.hpp")
    file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${pkg}/${kind}/${type}.idl idl_text)
    # The aliases of the types this one uses come with it.
    set(dependency_includes "")
    string(REGEX MATCHALL "#include \"[a-z_0-9]+/msg/[A-Za-z0-9]+\\.idl\"" deps "${idl_text}")
    foreach(dep IN LISTS deps)
      string(REGEX REPLACE "#include \"([a-z_0-9]+)/msg/([A-Za-z0-9]+)\\.idl\"" "\\1;\\2" parts "${dep}")
      list(GET parts 0 dep_pkg)
      list(GET parts 1 dep_type)
      vantage_snake_case(${dep_type} dep_snake)
      string(APPEND dependency_includes "#include <${dep_pkg}/msg/${dep_snake}.hpp>\n")
    endforeach()
    set(text "// Generated from idl/${pkg}/${kind}/${type}.idl; do not edit.\n#pragma once\n\n")
    string(APPEND text "#include \"${pkg}/${kind}/${type}.h\"\n\n${dependency_includes}#include <vantage/serialization/type_ops.hpp>\n\n")
    if(kind STREQUAL "msg")
      string(APPEND text "namespace ${pkg}::msg {\nusing ${type} = dds_::${type}_;\n}  // namespace ${pkg}::msg\n\n")
      _vantage_traits_text(${pkg} msg ${type} ${type}_ "${pkg}::msg::${type}" traits)
      string(APPEND text "namespace vantage {\n${traits}}  // namespace vantage\n")
      _vantage_ops_text(${pkg} msg "${pkg}::msg::${type}" ops)
      string(APPEND definitions "${ops}")
    else()
      string(APPEND text "namespace ${pkg}::srv {\nstruct ${type} {\n  using Request = dds_::${type}_Request_;\n  using Response = dds_::${type}_Response_;\n};\n}  // namespace ${pkg}::srv\n\n")
      _vantage_traits_text(${pkg} srv ${type}_Request ${type}_Request_ "${pkg}::srv::${type}::Request" req)
      _vantage_traits_text(${pkg} srv ${type}_Response ${type}_Response_ "${pkg}::srv::${type}::Response" resp)
      string(APPEND text "namespace vantage {\n${req}\n${resp}\ntemplate <>\nstruct ServiceTraits<${pkg}::srv::${type}> {\n  static constexpr std::string_view kRosType = \"${pkg}/srv/${type}\";\n};\n}  // namespace vantage\n")
      _vantage_ops_text(${pkg} srv "${pkg}::srv::${type}::Request" ops_req)
      _vantage_ops_text(${pkg} srv "${pkg}::srv::${type}::Response" ops_resp)
      string(APPEND definitions "${ops_req}${ops_resp}")
    endif()
    _vantage_write_if_changed("${header}" "${text}")
    string(APPEND includes "#include <${pkg}/${kind}/${snake}.hpp>\n")
    string(APPEND sources "    {\"${pkg}/${kind}/${type}\", R\"vantage_idl(${idl_text})vantage_idl\"},\n")
  endforeach()
  set(cpp "${gen}/support/${pkg}_${kind}_support.cpp")
  set(text "// Generated type support for ${pkg}/${kind}; do not edit.\n${includes}\n#include <vantage/serialization/cdr_type_ops.hpp>\n#include <vantage/serialization/idl_registry.hpp>\n\nnamespace vantage {\n\n${definitions}\nnamespace {\nconst IdlSource kSources[] = {\n${sources}};\nconst bool kRegistered = register_idl_sources(kSources);\n}  // namespace\n\n}  // namespace vantage\n")
  _vantage_write_if_changed("${cpp}" "${text}")
  set(${out_var} "${cpp}" PARENT_SCOPE)
endfunction()

# vantage_write_interface_registry(<packages> <out_var>): all_message_types() lists the TypeOps
# of every message, request and response type.
function(vantage_write_interface_registry packages out_var)
  set(gen ${PROJECT_BINARY_DIR}/idl_gen)
  set(includes "")
  set(entries "")
  foreach(pkg IN LISTS packages)
    foreach(type IN LISTS ${pkg}_msg)
      vantage_snake_case(${type} snake)
      string(APPEND includes "#include <${pkg}/msg/${snake}.hpp>\n")
      string(APPEND entries "      &MessageTraits<${pkg}::msg::${type}>::ops(),\n")
    endforeach()
    foreach(type IN LISTS ${pkg}_srv)
      vantage_snake_case(${type} snake)
      string(APPEND includes "#include <${pkg}/srv/${snake}.hpp>\n")
      string(APPEND entries "      &MessageTraits<${pkg}::srv::${type}::Request>::ops(),\n")
      string(APPEND entries "      &MessageTraits<${pkg}::srv::${type}::Response>::ops(),\n")
    endforeach()
  endforeach()
  set(cpp "${gen}/support/interface_registry.cpp")
  set(text "// Generated list of all interface types; do not edit.\n${includes}\n#include <vantage/serialization/interface_registry.hpp>\n\nnamespace vantage {\n\nconst std::vector<const TypeOps*>& all_message_types() {\n  static const std::vector<const TypeOps*> types = {\n${entries}  };\n  return types;\n}\n\n}  // namespace vantage\n")
  _vantage_write_if_changed("${cpp}" "${text}")
  set(${out_var} "${cpp}" PARENT_SCOPE)
endfunction()
