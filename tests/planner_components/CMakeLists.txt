# Tests of the planner components (navigator, exploration manager), in-process on simulated time
# with the real simulator, mapper and capture components loaded from their plugins.
if(NOT TARGET vantage_planner_components OR NOT TARGET vantage_hw_components
   OR NOT TARGET vantage_mapping_components)
  return()
endif()
vantage_test(vantage_planner_components_test
  SOURCES
    navigator_component_test.cpp
    exploration_manager_component_test.cpp
  LIBS
    vantage::runtime
    vantage::tf
    vantage::convert
    vantage::planner
    vantage::grid)
add_dependencies(vantage_planner_components_test
  vantage_planner_components vantage_hw_components vantage_mapping_components)
