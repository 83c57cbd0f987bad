# vantage_detectors: the detector factory (saliency | dnn | sim, chosen by name).
vantage_library(detectors
  SOURCES src/detector_factory.cpp
  PUBLIC_LIBS vantage::detection vantage::saliency vantage::dnn_detector
)
