# Tests of the mapping components, in-process on simulated time, with the simulated robot
# (hw's SimWorld component, loaded from its plugin) behind the topics, and the follower that
# rebuilds the angle grid from them.
if(NOT TARGET vantage_mapping_components OR NOT TARGET vantage_hw_components)
  return()
endif()
find_package(octomap REQUIRED)
vantage_test(vantage_mapping_components_test
  SOURCES
    sim_robot.cpp
    angle_grid_follower_test.cpp
    convert_mapping_test.cpp
    angle_grid_mapper_test.cpp
    panorama_capture_test.cpp
    panorama_map3d_test.cpp
  LIBS
    vantage_mapping_components
    vantage::runtime
    vantage::tf
    vantage::mapping_convert
    vantage::grid
    vantage::sim
    vantage::angle_grid
    vantage::panorama
    octomap
    octomath
    opencv_core
    opencv_imgcodecs)
# SimWorld comes from its plugin, loaded by class name as a container loads it.
add_dependencies(vantage_mapping_components_test vantage_hw_components)
