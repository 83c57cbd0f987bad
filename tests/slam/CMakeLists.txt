vantage_test(vantage_slam_test
  SOURCES
    tile_map_test.cpp
    scan_matcher_test.cpp
    resampling_test.cpp
    slam_filter_test.cpp
    carmen_log_test.cpp
    relations_test.cpp
    depth_to_scan_test.cpp
  LIBS vantage::slam vantage::grid opencv_core
  TIMEOUT 120)

vantage_test(vantage_slam_replay_test
  SOURCES intel_replay_test.cpp
  LIBS vantage::slam vantage::grid
  TIMEOUT 300)

vantage_test(vantage_slam_eval_test
  SOURCES slam_eval_test.cpp
  LIBS vantage::slam_tools
  TIMEOUT 300)
