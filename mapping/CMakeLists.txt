# Spatial representations: the shared grid primitives, SLAM, the angle occupancy grid,
# panoramas and the 3D map. Libraries here never link Fast DDS; mapping/components binds them.
add_subdirectory(grid)
