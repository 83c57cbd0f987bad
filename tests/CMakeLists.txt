# vantage_test(<name> SOURCES ... LIBS ... [LABELS ...] [ENVIRONMENT ...])
# One GoogleTest binary per module; every TEST becomes a ctest entry.
function(vantage_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VANTAGE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  vantage_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT} ENVIRONMENT "${ARG_ENVIRONMENT}")
endfunction()

# vantage_benchmark(<name> SOURCES ... LIBS ...): build/bin/vantage_bench_<name>.
function(vantage_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(vantage_bench_${name} ${ARG_SOURCES})
  target_link_libraries(vantage_bench_${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_compile_definitions(vantage_bench_${name} PRIVATE
    VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VANTAGE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  vantage_warnings(vantage_bench_${name})
endfunction()

if(VANTAGE_BUILD_TESTS)
  add_subdirectory(base)
  add_subdirectory(grid)
endif()
if(VANTAGE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
