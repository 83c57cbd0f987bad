# vantage_panorama: cylindrical RGB-D panoramas (stitching, files, planar scans, memory report).
vantage_library(panorama
  SOURCES
    src/panorama.cpp
    src/panorama_io.cpp
    src/panorama_scan.cpp
    src/panorama_memory.cpp
  PUBLIC_LIBS vantage::base opencv_core
  PRIVATE_LIBS opencv_imgproc opencv_imgcodecs
)
# The stitching loop vectorises only when sqrt need not set errno (its arguments are never
# negative) and comparisons need not preserve floating-point exception flags (never read here).
target_compile_options(vantage_panorama PRIVATE -fno-math-errno -fno-trapping-math)
