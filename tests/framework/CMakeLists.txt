# Framework tests. Each binary runs on its own DDS domain, on loopback only.
vantage_test(vantage_framework_pubsub_test
  SOURCES pubsub_test.cpp
  LIBS vantage::runtime
  ENVIRONMENT "ROS_DOMAIN_ID=41;ROS_LOCALHOST_ONLY=1")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/behaviour/CMakeLists.txt)
  add_subdirectory(behaviour)
endif()

vantage_test(vantage_framework_serialization_test
  SOURCES serialization_test.cpp
  LIBS vantage::interfaces)

vantage_test(vantage_framework_rogue_sample_test
  SOURCES rogue_sample_test.cpp
  LIBS vantage::runtime fastrtps fastcdr
  ENVIRONMENT "ROS_DOMAIN_ID=42;ROS_LOCALHOST_ONLY=1")

vantage_test(vantage_framework_wire_test
  SOURCES wire_test.cpp
  LIBS vantage::runtime
  ENVIRONMENT "ROS_DOMAIN_ID=43;ROS_LOCALHOST_ONLY=1"
  TIMEOUT 300)

vantage_test(vantage_framework_convert_test
  SOURCES convert_test.cpp
  LIBS vantage::convert)

vantage_test(vantage_framework_option_binding_test
  SOURCES option_binding_test.cpp
  LIBS vantage::runtime)
