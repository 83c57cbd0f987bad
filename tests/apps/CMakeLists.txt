# The vantage tool's mission report, and `vantage explore` end to end on a shipped world.
vantage_test(vantage_mission_report_test
  SOURCES mission_report_test.cpp ${PROJECT_SOURCE_DIR}/apps/vantage/mission_report.cpp
  LIBS vantage::fusion vantage::grid opencv_imgproc opencv_imgcodecs yaml-cpp)
target_include_directories(vantage_mission_report_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/vantage)

vantage_test(vantage_explore_test
  SOURCES explore_test.cpp
  LIBS yaml-cpp
  TIMEOUT 600)
add_dependencies(vantage_explore_test vantage)

# vantage eval: its library (statistics, summary reading, tables, plots), then the verb end to
# end on a tiny grid of real missions.
vantage_test(vantage_eval_library_test
  SOURCES statistics_test.cpp results_table_test.cpp
  LIBS vantage::eval opencv_imgcodecs)

vantage_test(vantage_eval_test
  SOURCES eval_test.cpp
  LIBS yaml-cpp
  TIMEOUT 300)
add_dependencies(vantage_eval_test vantage)
