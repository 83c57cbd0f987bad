vantage_test(vantage_sim_test
  SOURCES
    world_test.cpp
    drive_test.cpp
    laser_test.cpp
    camera_test.cpp
    simulation_test.cpp
    options_test.cpp
  LIBS vantage::sim opencv_core opencv_imgcodecs)
