# vantage_angle_grid: the angle-enhanced occupancy grid (tiles, incremental exchange, flattening)
# and the follower that rebuilds it from the exchanged updates.
vantage_library(angle_grid
  SOURCES src/angle_grid.cpp src/angle_grid_follower.cpp
  PUBLIC_LIBS vantage::base vantage::grid
)
