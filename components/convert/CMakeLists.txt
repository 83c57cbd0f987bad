# vantage_convert: messages <-> library types, shared by every component (images, scans,
# occupancy grids, poses, transforms and times).
vantage_library(convert
  SOURCES src/geometry.cpp src/image.cpp src/laser_scan.cpp src/occupancy_grid.cpp
  PUBLIC_LIBS vantage::interfaces vantage::base vantage::grid opencv_core Eigen3::Eigen
)
