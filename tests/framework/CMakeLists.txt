# Framework tests. Each binary runs on its own DDS domain, on loopback only.
vantage_test(vantage_framework_pubsub_test
  SOURCES pubsub_test.cpp
  LIBS vantage::runtime
  ENVIRONMENT "ROS_DOMAIN_ID=41;ROS_LOCALHOST_ONLY=1")
