# Tests of the perception components and of the pieces they bind: detection on panoramas, the
# message conversions, the label-based planners. In-process (no DDS), deterministic.
if(NOT TARGET vantage_perception_components OR NOT TARGET vantage_sim)
  return()
endif()
vantage_test(vantage_perception_panorama_test
  SOURCES
    panorama_detection_test.cpp
    convert_detection_test.cpp
  LIBS vantage::perception_panorama vantage::convert_perception opencv_imgproc)

if(TARGET vantage_perception_planning)
  vantage_test(vantage_perception_planning_test
    SOURCES label_planners_test.cpp
    LIBS vantage::perception_planning)
endif()

vantage_test(vantage_perception_components_test
  SOURCES
    panorama_scene.cpp
    detector_component_test.cpp
    fusion_component_test.cpp
  LIBS
    vantage::runtime
    vantage::convert_mapping
    vantage::convert_perception
    vantage::perception_panorama
    vantage::sim
    vantage::hw_messages
    opencv_imgproc
  TIMEOUT 120)
# The tests load the plugin by class name, as a container does.
add_dependencies(vantage_perception_components_test vantage_perception_components)
