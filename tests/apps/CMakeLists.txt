# The vantage tool's mission report, and `vantage explore` end to end on a shipped world.
vantage_test(vantage_mission_report_test
  SOURCES mission_report_test.cpp ${PROJECT_SOURCE_DIR}/apps/vantage/mission_report.cpp
  LIBS vantage::fusion vantage::grid opencv_imgproc opencv_imgcodecs yaml-cpp)
target_include_directories(vantage_mission_report_test PRIVATE ${PROJECT_SOURCE_DIR}/apps/vantage)

vantage_test(vantage_explore_test
  SOURCES explore_test.cpp
  LIBS yaml-cpp
  TIMEOUT 600
  ENVIRONMENT "ROS_DOMAIN_ID=45;ROS_LOCALHOST_ONLY=1")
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

# The mission split across a robot and a base station in two network namespaces joined by a
# veth pair, with the link cut for 10 s in the middle (needs root; skipped otherwise). Each runs
# alone: four processes paced at three times real time load both cores, and other tests have
# timing of their own.
add_test(NAME vantage_split_mission_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/split_mission_test.sh $<TARGET_FILE:vantage> --cut 10)
set_tests_properties(vantage_split_mission_test PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS network RUN_SERIAL TRUE)
# The same with 30% of the packets dropped each way for the whole mission (nftables).
add_test(NAME vantage_split_mission_loss_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/split_mission_test.sh $<TARGET_FILE:vantage> --loss 30)
set_tests_properties(vantage_split_mission_loss_test PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS network RUN_SERIAL TRUE)
