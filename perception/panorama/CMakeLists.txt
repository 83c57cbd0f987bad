# vantage_perception_panorama: detection on cylindrical panoramas (tiled detection, the
# panorama's PixelToPoint, ground truth of a panorama for the sim detector).
vantage_library(perception_panorama
  SOURCES src/panorama_detection.cpp
  PUBLIC_LIBS vantage::detection vantage::fusion vantage::panorama vantage::base Eigen3::Eigen
              opencv_core
)
