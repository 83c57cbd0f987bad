# vantage_runtime: nodes, publishers and subscriptions over one API with two transports
# (in-process zero copy, Fast DDS across processes), services, executors, clocks, parameters.
# Fast DDS stays private: public headers do not include it.
vantage_library(runtime
  SOURCES
    src/clock.cpp
    src/component.cpp
    src/component_loader.cpp
    src/container.cpp
    src/generic_publisher.cpp
    src/generic_subscription.cpp
    src/graph.cpp
    src/lifecycle_node.cpp
    src/context.cpp
    src/dds_participant.cpp
    src/executor.cpp
    src/inprocess_bus.cpp
    src/logging.cpp
    src/names.cpp
    src/option_binding.cpp
    src/node.cpp
    src/parameter_file.cpp
    src/parameter_messages.cpp
    src/parameters.cpp
    src/plugin_index.cpp
    src/publisher.cpp
    src/qos.cpp
    src/service.cpp
    src/subscription.cpp
    src/timer.cpp
  PUBLIC_LIBS vantage::base vantage::serialization vantage::interfaces spdlog::spdlog Threads::Threads
  PRIVATE_LIBS fastrtps fastcdr ${CMAKE_DL_LIBS}
)
