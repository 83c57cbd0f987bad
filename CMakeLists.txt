cmake_minimum_required(VERSION 3.25)
# C as well: Debian's VTK (behind PCL) links MPI::MPI_C, which CMake finds only with C enabled.
project(vantage VERSION 0.1.0 LANGUAGES C CXX)

# The framework (idl/, components/ runtime, apps/) needs Fast DDS; the pure libraries under
# hw/ mapping/ planner/ perception/ do not and can be built alone with VANTAGE_BUILD_FRAMEWORK=OFF.
option(VANTAGE_BUILD_FRAMEWORK "Build the DDS framework, components and the vantage CLI" ON)
option(VANTAGE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VANTAGE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# The robot modules to build; a framework-only build can leave them out.
set(VANTAGE_MODULES "hw;mapping;planner;perception" CACHE STRING "Robot modules to build")
if("planner" IN_LIST VANTAGE_MODULES AND NOT "mapping" IN_LIST VANTAGE_MODULES)
  message(FATAL_ERROR "VANTAGE_MODULES: planner needs mapping (it reads the angle grid)")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/static)
# Executables find the project's shared libraries and plugins next to them.
set(CMAKE_BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt 9 REQUIRED)
find_package(spdlog 1.10 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
if(VANTAGE_BUILD_FRAMEWORK)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
endif()
if(VANTAGE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(VANTAGE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Warnings as errors on the project's own code (never on generated code). GCC 12 reports
# -Wrestrict false positives inside std::string's operator+ at -O3 (GCC bug 105329).
function(vantage_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror -Wno-restrict)
endfunction()

# vantage_library(<name> SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# Builds vantage_<name> with include/ as its public include directory and the alias vantage::<name>.
function(vantage_library name)
  cmake_parse_arguments(ARG "HEADER_ONLY" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  if(ARG_HEADER_ONLY)
    add_library(vantage_${name} INTERFACE)
    target_include_directories(vantage_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(vantage_${name} INTERFACE ${ARG_PUBLIC_LIBS})
  else()
    add_library(vantage_${name} SHARED ${ARG_SOURCES})
    target_include_directories(vantage_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(vantage_${name} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
    vantage_warnings(vantage_${name})
  endif()
  add_library(vantage::${name} ALIAS vantage_${name})
endfunction()

# vantage_component_library(<target> SOURCES ... CLASSES ... [LIBS ...] [OUTPUT_DIRECTORY dir])
# A plugin library of components (registered with VANTAGE_REGISTER_COMPONENT) and its index
# <dir>/<target>.components listing CLASSES, which component loaders read (default dir: build/lib).
function(vantage_component_library target)
  cmake_parse_arguments(ARG "" "OUTPUT_DIRECTORY" "SOURCES;CLASSES;LIBS" ${ARGN})
  if(NOT ARG_OUTPUT_DIRECTORY)
    set(ARG_OUTPUT_DIRECTORY ${CMAKE_LIBRARY_OUTPUT_DIRECTORY})
  endif()
  add_library(${target} SHARED ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE vantage::runtime ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
  vantage_warnings(${target})
  string(REPLACE ";" "\n" classes "${ARG_CLASSES}")
  file(WRITE ${ARG_OUTPUT_DIRECTORY}/${target}.components "${classes}\n")
endfunction()

# vantage_planner_plugin_library(<target> SOURCES ... PLANNERS ... [LIBS ...])
# A library of goal-selector plugins (registered with VANTAGE_REGISTER_GOAL_SELECTORS, see
# planner/include/vantage/planner/planners.hpp) and its index <libdir>/<target>.planners listing
# PLANNERS, from which the exploration manager opens the library of the planner it is told to
# use. No framework: such a library links the planner and its own module only.
function(vantage_planner_plugin_library target)
  cmake_parse_arguments(ARG "" "" "SOURCES;PLANNERS;LIBS" ${ARGN})
  add_library(${target} SHARED ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE vantage::planner ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_LIBRARY_OUTPUT_DIRECTORY})
  vantage_warnings(${target})
  string(REPLACE ";" "\n" planners "${ARG_PLANNERS}")
  file(WRITE ${CMAKE_LIBRARY_OUTPUT_DIRECTORY}/${target}.planners "${planners}\n")
endfunction()

# Layers, bottom up (see DESIGN.md): base and grid primitives, the pure libraries, then the
# framework (messages, runtime) and the components that bind libraries to topics, then the CLI.
add_subdirectory(components/base)
add_subdirectory(components/grid)
foreach(module IN LISTS VANTAGE_MODULES)
  add_subdirectory(${module})
endforeach()
if(VANTAGE_BUILD_FRAMEWORK)
  add_subdirectory(idl)
  add_subdirectory(components)
  add_subdirectory(apps)
endif()
if(VANTAGE_BUILD_TESTS OR VANTAGE_BUILD_BENCHMARKS)
  add_subdirectory(tests)
endif()
