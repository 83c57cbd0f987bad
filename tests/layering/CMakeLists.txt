# DESIGN.md's rules on who may include whom, checked on the sources at every test run; and the
# checker itself on a tree that breaks each rule once.
add_test(NAME LayeringTest.SourcesFollowDesign
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P
          ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
add_test(NAME LayeringTest.ViolationsAreFound
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/violations -P
          ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(LayeringTest.ViolationsAreFound PROPERTIES
  PASS_REGULAR_EXPRESSION "5 layering violations")
