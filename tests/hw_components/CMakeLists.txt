# The simulated robot's component (hw/components), loaded from its plugin into a container.
if(NOT TARGET vantage_hw_components)
  return()
endif()
vantage_test(vantage_hw_components_test
  SOURCES sim_world_test.cpp
  LIBS vantage::runtime vantage::convert vantage::sim opencv_core opencv_imgcodecs)
add_dependencies(vantage_hw_components_test vantage_hw_components)
