# vantage_hw_messages: the simulated robot's messages built from vantage::sim samples (odometry,
# ground truth, objects in view, world objects, collisions, the static mounts), for the SimWorld
# component and for tests that publish what it would.
vantage_library(hw_messages
  SOURCES src/sim_world_messages.cpp
  PUBLIC_LIBS vantage::interfaces vantage::sim
  PRIVATE_LIBS vantage::convert
)
