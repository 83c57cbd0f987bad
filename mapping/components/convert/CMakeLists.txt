# vantage_mapping_convert: the mapping module's messages (angle grid tiles, panoramas) <-> its
# library types, as overloads of vantage::convert::to_message / from_message. Headers under
# vantage/mapping/convert/.
vantage_library(mapping_convert
  SOURCES src/angle_grid.cpp src/panorama.cpp
  PUBLIC_LIBS vantage::convert vantage::angle_grid vantage::panorama
  PRIVATE_LIBS opencv_imgcodecs opencv_imgproc  # the compressed panoramas' PNG
)
