# vantage_bench_mapping: angle-grid insertion against OctoMap, panorama stitching.
# Included from tests/bench/CMakeLists.txt; paths are relative to this file.
find_package(octomap REQUIRED)
vantage_benchmark(mapping
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/mapping_angle_grid.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mapping_panorama.cpp
    ${CMAKE_CURRENT_LIST_DIR}/../mapping/synthetic_room.cpp
  LIBS vantage::angle_grid vantage::grid vantage::panorama octomap octomath
       benchmark::benchmark_main
)
target_include_directories(vantage_bench_mapping PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../mapping)
