# vantage_tf: the transform tree of the robot (map -> odom -> base_link -> sensors): a buffer with
# time interpolation, a listener fed by /tf and /tf_static, and broadcasters.
vantage_library(tf
  SOURCES
    src/transform_broadcaster.cpp
    src/transform_buffer.cpp
    src/transform_listener.cpp
  PUBLIC_LIBS vantage::runtime vantage::convert Eigen3::Eigen
)
