# Tests of the SLAM components (Slam, DepthToScan), in-process on simulated time: the simulated
# robot (hw's SimWorld component, through the harness of ../mapping_components) publishes the
# scans and the drifting odometry as TF.
if(NOT TARGET vantage_mapping_components OR NOT TARGET vantage_hw_components)
  return()
endif()
vantage_test(vantage_slam_components_test
  SOURCES
    sim_feed.cpp
    ../mapping_components/sim_robot.cpp
    slam_component_test.cpp
    depth_to_scan_component_test.cpp
  LIBS
    vantage::runtime
    vantage::tf
    vantage::convert
    vantage::sim
    vantage::grid
    opencv_core)
# The components come from the plugins, loaded by class name as a container loads them.
add_dependencies(vantage_slam_components_test vantage_mapping_components vantage_hw_components)
