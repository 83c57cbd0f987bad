# The framework's demo components: a talker and a listener on /chatter, like ROS 2's demo_nodes_cpp.
vantage_component_library(vantage_demo_components
  SOURCES talker.cpp listener.cpp
  CLASSES vantage::demo::Talker vantage::demo::Listener)
