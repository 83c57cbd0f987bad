# The thinning test compares against OpenCV's own Zhang-Suen (ximgproc).
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc ximgproc)
vantage_test(vantage_planner_test
  SOURCES
    csqmi_test.cpp
    skeleton_test.cpp
    goal_selection_test.cpp
    frontier_test.cpp
    nbv_lines_test.cpp
    teleop_test.cpp
    navigation_test.cpp
    exploration_manager_test.cpp
  LIBS vantage::planner vantage::grid opencv_core opencv_imgproc opencv_ximgproc)
