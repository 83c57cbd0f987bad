# vantage_map3d: the coloured OctoMap and per-panorama point clouds. The only library that links
# PCL; neither PCL nor OctoMap appears in its public headers.
find_package(octomap REQUIRED)
# Debian's VTK (pulled in by PCL's io component) names MPI::MPI_C in its link interface (the
# project enables C for it).
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters)
vantage_library(map3d
  SOURCES
    src/color_octree.cpp
    src/point_cloud.cpp
  PUBLIC_LIBS vantage::panorama vantage::base
  PRIVATE_LIBS octomap octomath pcl_common pcl_io pcl_filters
)
