# The vantage command-line tool: build/bin/vantage.
add_executable(vantage
  vantage/main.cpp
  vantage/cli.cpp
  vantage/run_command.cpp
  vantage/component_command.cpp
  vantage/topic_command.cpp
  vantage/param_command.cpp)
target_link_libraries(vantage PRIVATE vantage::runtime)
vantage_warnings(vantage)
# Components a user runs with `vantage run` are built with the tool.
add_dependencies(vantage vantage_demo_components)
