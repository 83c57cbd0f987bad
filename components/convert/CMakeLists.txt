# vantage_convert: messages <-> the framework's own types, shared by every component: times,
# poses and transforms, images, laser scans and occupancy grids. A module's types have their
# conversions in the module (mapping/components/convert, perception/components/convert).
vantage_library(convert
  SOURCES src/geometry.cpp src/image.cpp src/laser_scan.cpp src/occupancy_grid.cpp
  PUBLIC_LIBS vantage::interfaces vantage::base vantage::grid opencv_core Eigen3::Eigen
)
