# The framework runtime (components/base is added first by the top level: every layer uses it).
add_subdirectory(serialization)
add_subdirectory(runtime)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tf/CMakeLists.txt)
  add_subdirectory(tf)
endif()
add_subdirectory(demo)
