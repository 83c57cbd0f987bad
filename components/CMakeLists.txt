# The framework runtime (components/base and components/grid, the primitives every layer uses,
# are added first by the top level).
add_subdirectory(serialization)
add_subdirectory(runtime)
add_subdirectory(convert)
add_subdirectory(tf)
add_subdirectory(demo)
