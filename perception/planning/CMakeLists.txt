# vantage_perception_planning: the object-map goal selectors nbv_labels and nbv_combined, a
# goal-selector plugin of the planner (no DDS). Opened, it registers them with
# planner::GoalSelectorRegistry (VANTAGE_REGISTER_GOAL_SELECTORS in label_planners.cpp); its
# index <libdir>/vantage_perception_planning.planners lists them, so the exploration manager
# opens it by planner name (vantage/plugin_index.hpp).
vantage_planner_plugin_library(vantage_perception_planning
  SOURCES src/label_planners.cpp
  PLANNERS nbv_labels nbv_combined
)
# Its header, for tests and programs that make the selectors themselves.
target_include_directories(vantage_perception_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vantage_perception_planning PUBLIC vantage::planner vantage::fusion
                                                          vantage::grid vantage::base)
add_library(vantage::perception_planning ALIAS vantage_perception_planning)
