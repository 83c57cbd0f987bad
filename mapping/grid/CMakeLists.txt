# vantage_grid: grid geometry, the shared line iterator, plain occupancy grids and map_server I/O.
vantage_library(grid
  SOURCES src/map_io.cpp
  PUBLIC_LIBS vantage::base
  PRIVATE_LIBS opencv_core opencv_imgcodecs
)
