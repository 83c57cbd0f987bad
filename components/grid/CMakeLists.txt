# vantage_grid: grid geometry, the shared line iterator, plain occupancy grids and map_server I/O.
# Map images are PGM (read and written natively) or PNG (libpng): a process that reads or writes
# maps does not load OpenCV's image codecs.
find_package(PNG REQUIRED)
vantage_library(grid
  SOURCES src/image_io.cpp src/map_io.cpp
  PUBLIC_LIBS vantage::base
  PRIVATE_LIBS PNG::PNG
)
