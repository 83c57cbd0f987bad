# vantage_detection: detection types, the Detector interface, the ground-truth driven detector.
vantage_library(detection
  SOURCES
    src/detection.cpp
    src/sim_detector.cpp
  PUBLIC_LIBS vantage::base opencv_core
)
