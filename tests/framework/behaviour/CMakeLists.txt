# Framework behaviour tests: parameters, composition, fault isolation, the topic CLI, executors,
# lifecycle and services. Each binary has its own DDS domain (50-56), on loopback only; the
# tests that start `vantage` subprocesses find the test components on VANTAGE_COMPONENT_PATH.

set(behaviour_plugin_dir ${CMAKE_BINARY_DIR}/tests/plugins)
vantage_component_library(vantage_behaviour_test_components
  SOURCES plugins/test_components.cpp
  CLASSES
    vantage::behaviour::Configurable
    vantage::behaviour::ThrowingTimer
    vantage::behaviour::ThrowingSubscriber
    vantage::behaviour::ThrowingConstructor
    vantage::behaviour::ManagedTalker
  OUTPUT_DIRECTORY ${behaviour_plugin_dir})

# behaviour_test(<name> <domain id> <sources...>)
# The environment is applied after test discovery: gtest_discover_tests splits a list-valued
# ENVIRONMENT into separate arguments, so only its first entry would reach the tests.
function(behaviour_test name domain)
  set(target vantage_framework_${name}_test)
  vantage_test(${target} SOURCES ${ARGN} LIBS vantage::runtime LABELS framework TIMEOUT 60)
  target_include_directories(${target} PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
  # The tests run the CLI and load the demo and test components.
  add_dependencies(${target} vantage vantage_demo_components vantage_behaviour_test_components)
  set(environment
    "ROS_DOMAIN_ID=${domain};ROS_LOCALHOST_ONLY=1;VANTAGE_COMPONENT_PATH=${behaviour_plugin_dir}")
  set(environment_file ${CMAKE_CURRENT_BINARY_DIR}/${target}_environment.cmake)
  file(WRITE ${environment_file}
    "if(${target}_TESTS)\n"
    "  set_tests_properties(\${${target}_TESTS} PROPERTIES ENVIRONMENT [==[${environment}]==])\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${environment_file})
endfunction()

behaviour_test(parameters 50 parameters_test.cpp)
behaviour_test(composition 51 composition_test.cpp)
behaviour_test(fault 52 fault_test.cpp)
behaviour_test(topic_cli 53 topic_cli_test.cpp)
behaviour_test(executor 54 executor_test.cpp)
behaviour_test(lifecycle 55 lifecycle_test.cpp)
behaviour_test(service 56 service_test.cpp)
