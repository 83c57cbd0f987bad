# vantage_base: the primitives every layer shares (results and errors, time, planar poses,
# strict YAML reading). No DDS, no OpenCV.
vantage_library(base
  SOURCES
    src/yaml_reader.cpp
    src/time.cpp
    src/depth_camera.cpp
  PUBLIC_LIBS Eigen3::Eigen fmt::fmt yaml-cpp
)
