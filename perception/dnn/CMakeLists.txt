# vantage_dnn_detector: OpenCV dnn inference of a user-supplied detector and its output decoding.
vantage_library(dnn_detector
  SOURCES
    src/dnn_decode.cpp
    src/dnn_detector.cpp
  PUBLIC_LIBS vantage::detection opencv_core
  PRIVATE_LIBS opencv_dnn opencv_imgproc
)
