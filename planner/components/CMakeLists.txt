# The planner's components: vantage::planner::NavigatorNode (goals in, /cmd_vel and /plan out)
# and vantage::planner::ExplorationManagerNode (capture, choose, navigate, capture ...). The
# manager makes its planner from the goal-selector plugins: the planner library's own, and those
# of any library whose .planners index lists the chosen name (vantage_planner_plugin_library).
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
    vantage::mapping_convert
    vantage::tf
)
