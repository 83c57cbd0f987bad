# Tests of the mapping libraries: angle grid, panoramas, 3D map.
vantage_test(vantage_angle_grid_test
  SOURCES angle_grid_test.cpp
  LIBS vantage::angle_grid)
vantage_test(vantage_panorama_test
  SOURCES panorama_test.cpp synthetic_room.cpp
  LIBS vantage::panorama vantage::angle_grid opencv_core opencv_imgcodecs)
find_package(octomap REQUIRED)
vantage_test(vantage_map3d_test
  SOURCES map3d_test.cpp synthetic_room.cpp
  LIBS vantage::map3d octomap octomath opencv_core)
