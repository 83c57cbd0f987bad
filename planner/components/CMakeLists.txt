# The planner's components: vantage::planner::NavigatorNode (goals in, /cmd_vel and /plan out)
# and vantage::planner::ExplorationManagerNode (capture, choose, navigate, capture ...).
vantage_component_library(vantage_planner_components
  SOURCES
    navigator_component.cpp
    exploration_manager_component.cpp
  CLASSES
    vantage::planner::NavigatorNode
    vantage::planner::ExplorationManagerNode
  LIBS
    vantage::planner
    vantage::angle_grid
    vantage::convert
    vantage::convert_mapping
    vantage::tf
)
# The perception module's label planners, when it is built (configured after this folder, hence
# the generator expressions).
target_link_libraries(vantage_planner_components PRIVATE
  $<TARGET_NAME_IF_EXISTS:vantage_perception_planning>)
target_compile_definitions(vantage_planner_components PRIVATE
  $<$<TARGET_EXISTS:vantage_perception_planning>:VANTAGE_WITH_LABEL_PLANNERS>)
