# The module's message conversions (vantage::mapping_convert), for its components and for those
# of other modules that read angle grids and panoramas.
add_subdirectory(convert)

# The mapping components: SLAM, depth to scan, the angle-grid mapper, panorama capture, the 3D
# map and the panoramas' link from robot to base station, in one plugin. The headers under
# include/ are for tests that need a component's class.
vantage_component_library(vantage_mapping_components
  SOURCES
    slam_component.cpp
    depth_to_scan_component.cpp
    angle_grid_mapper_component.cpp
    panorama_capture_component.cpp
    panorama_map3d_component.cpp
    panorama_link_component.cpp
  CLASSES
    vantage::mapping::Slam
    vantage::mapping::DepthToScan
    vantage::mapping::AngleGridMapper
    vantage::mapping::PanoramaCapture
    vantage::mapping::PanoramaMap3D
    vantage::mapping::PanoramaLinkSender
    vantage::mapping::PanoramaLinkReceiver
  LIBS
    vantage::slam
    vantage::angle_grid
    vantage::panorama
    vantage::map3d
    vantage::mapping_convert
    vantage::tf
)
target_include_directories(vantage_mapping_components PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
