# vantage_slam: 2D SLAM with a Rao-Blackwellized particle filter (GMapping's algorithm), the
# CARMEN log reader, the relative-relations metric and depth-image-to-scan conversion. No DDS.
vantage_library(slam
  SOURCES
    src/tile_map.cpp
    src/scan_matcher.cpp
    src/motion_model.cpp
    src/resampling.cpp
    src/slam_options.cpp
    src/slam_filter.cpp
    src/carmen_log.cpp
    src/relations.cpp
    src/depth_to_scan.cpp
  PUBLIC_LIBS vantage::base vantage::grid opencv_core
)

# The offline evaluation tool's logic (the vantage CLI verb `slam-eval`) and a standalone main.
add_library(vantage_slam_tools SHARED tools/slam_eval.cpp)
target_include_directories(vantage_slam_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools)
# Map files through vantage_grid (PGM natively, PNG with libpng): the tool does not load OpenCV's
# image codecs (about 45 MB of resident memory with GDAL, HDF5 and poppler behind them).
target_link_libraries(vantage_slam_tools PRIVATE vantage::slam vantage::grid)
vantage_warnings(vantage_slam_tools)
add_library(vantage::slam_tools ALIAS vantage_slam_tools)

add_executable(vantage_slam_eval tools/slam_eval_cli.cpp)
target_link_libraries(vantage_slam_eval PRIVATE vantage::slam_tools)
vantage_warnings(vantage_slam_eval)
