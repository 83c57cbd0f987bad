# Tests of the SLAM components (Slam, DepthToScan), in-process on simulated time: the simulated
# robot of vantage::sim publishes the scans and the drifting odometry as TF.
if(NOT TARGET vantage_mapping_components OR NOT TARGET vantage_sim)
  return()
endif()
vantage_test(vantage_slam_components_test
  SOURCES
    sim_feed.cpp
    slam_component_test.cpp
    depth_to_scan_component_test.cpp
  LIBS
    vantage::runtime
    vantage::tf
    vantage::convert
    vantage::sim
    vantage::grid
    opencv_core)
# The components come from the plugin, loaded by class name as a container loads them.
add_dependencies(vantage_slam_components_test vantage_mapping_components)
