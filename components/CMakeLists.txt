# The framework runtime (components/base is added first by the top level: every layer uses it).
add_subdirectory(serialization)
add_subdirectory(runtime)
add_subdirectory(convert)
add_subdirectory(tf)
add_subdirectory(demo)
