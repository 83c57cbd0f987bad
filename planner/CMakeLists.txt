# planner: pure libraries (no DDS): CSQMI on the angle grid, goal selection over the free-space
# skeleton, the frontier and next-best-view baselines, navigation and the exploration loop.
# Components binding them to topics live under planner/components/ (framework builds only).

# Planners read the angle grid (mapping/angle_grid), so the mapping module is required.
vantage_library(planner
  SOURCES
    src/planner_error.cpp
    src/csqmi.cpp
    src/skeleton.cpp
    src/partition.cpp
    src/grid_search.cpp
    src/goal_selector.cpp
    src/csqmi_selector.cpp
    src/frontier.cpp
    src/nbv_lines.cpp
    src/teleop.cpp
    src/planners.cpp
    src/costmap.cpp
    src/global_planner.cpp
    src/path_follower.cpp
    src/navigator.cpp
    src/exploration_manager.cpp
    src/validation.cpp
  PUBLIC_LIBS vantage::base vantage::grid vantage::angle_grid
  PRIVATE_LIBS opencv_core opencv_imgproc
)

# The components (navigation, the exploration manager) need the framework.
if(VANTAGE_BUILD_FRAMEWORK)
  add_subdirectory(components)
endif()
