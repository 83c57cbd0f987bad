# vantage_convert: messages <-> library types, shared by every component (images, scans,
# occupancy grids, poses, transforms and times).
vantage_library(convert
  SOURCES src/geometry.cpp src/image.cpp src/laser_scan.cpp src/occupancy_grid.cpp
  PUBLIC_LIBS vantage::interfaces vantage::base vantage::grid opencv_core Eigen3::Eigen
)
# vantage_convert_mapping: the mapping module's messages (angle grid tiles, panoramas), apart so
# that only their users link the mapping libraries; built when that module is.
if(TARGET vantage_angle_grid AND TARGET vantage_panorama)
  vantage_library(convert_mapping
    SOURCES src/angle_grid.cpp src/panorama.cpp
    PUBLIC_LIBS vantage::convert vantage::angle_grid vantage::panorama
  )
endif()
