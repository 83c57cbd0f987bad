# vantage_saliency: VOCUS2-style saliency, salient blobs and Felzenszwalb-Huttenlocher candidates.
vantage_library(saliency
  SOURCES
    src/saliency_map.cpp
    src/salient_blobs.cpp
    src/saliency_detector.cpp
  PUBLIC_LIBS vantage::detection opencv_core
  PRIVATE_LIBS opencv_imgproc opencv_ximgproc
)
