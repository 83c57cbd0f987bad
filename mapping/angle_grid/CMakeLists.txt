# vantage_angle_grid: the angle-enhanced occupancy grid (tiles, incremental exchange, flattening).
vantage_library(angle_grid
  SOURCES src/angle_grid.cpp
  PUBLIC_LIBS vantage::base vantage::grid
)
