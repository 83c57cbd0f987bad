# vantage_perception_planning: the object-map goal selectors nbv_labels and nbv_combined for the
# planner's GoalSelectorFactory.
vantage_library(perception_planning
  SOURCES src/label_planners.cpp
  PUBLIC_LIBS vantage::planner vantage::fusion vantage::grid vantage::base
)
