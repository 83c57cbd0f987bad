# The framework runtime (components/base is added first by the top level: every layer uses it).
add_subdirectory(serialization)
add_subdirectory(runtime)
