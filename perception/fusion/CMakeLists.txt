# vantage_fusion: 2D detections -> labelled voxels -> fused 3D objects; label uncertainty and the
# information gain of a candidate view; object-level evaluation; objects.json.
vantage_library(fusion
  SOURCES
    src/label_map.cpp
    src/projection.cpp
    src/objects.cpp
    src/label_uncertainty.cpp
    src/evaluation.cpp
  PUBLIC_LIBS vantage::detection vantage::grid vantage::base Eigen3::Eigen opencv_core
)
