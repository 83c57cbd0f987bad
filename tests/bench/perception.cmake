# vantage_bench_perception: saliency pipeline per frame and per panorama, fusion per detection.
vantage_benchmark(perception
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/perception_bench.cpp
  LIBS vantage::saliency vantage::fusion opencv_core opencv_imgproc)
