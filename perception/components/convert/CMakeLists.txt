# vantage_perception_convert: the perception module's messages <-> its library types (2D
# detections, simulator ground truth, fused objects), for its components and the tools.
vantage_library(perception_convert
  SOURCES src/detection.cpp
  PUBLIC_LIBS vantage::convert vantage::detection vantage::fusion
)
