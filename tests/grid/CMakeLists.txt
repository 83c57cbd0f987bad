# OpenCV's image codecs only as the oracle the native PGM/PNG decoder is compared with.
vantage_test(vantage_grid_test
  SOURCES line_iterator_test.cpp map_io_test.cpp image_io_test.cpp
  LIBS vantage::grid opencv_core opencv_imgcodecs)
