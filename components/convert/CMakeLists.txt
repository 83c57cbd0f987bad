# vantage_convert: messages <-> library types, shared by every component (images, scans,
# occupancy grids, poses, transforms and times).
vantage_library(convert
  SOURCES src/geometry.cpp src/image.cpp src/laser_scan.cpp src/occupancy_grid.cpp
  PUBLIC_LIBS vantage::interfaces vantage::base vantage::grid opencv_core Eigen3::Eigen
)
# vantage_convert_perception: the perception module's messages (2D detections, simulator ground
# truth, fused objects); built when that module is.
if(TARGET vantage_detection AND TARGET vantage_fusion)
  vantage_library(convert_perception
    SOURCES src/detection.cpp
    PUBLIC_LIBS vantage::convert vantage::detection vantage::fusion
  )
endif()
