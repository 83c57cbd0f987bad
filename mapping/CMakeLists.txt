# Spatial representations: SLAM, the angle occupancy grid, panoramas and the 3D map. Libraries
# here never link Fast DDS; mapping/components binds them. The grid primitives they share with
# every module are below them, in components/grid.
foreach(module slam angle_grid panorama map3d)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
if(VANTAGE_BUILD_FRAMEWORK)
  add_subdirectory(components)
endif()
