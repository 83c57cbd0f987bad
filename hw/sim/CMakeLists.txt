# vantage_sim: the simulated robot (worlds, differential drive, UTM-30LX and Xtion Pro Live
# models, ground truth, deterministic sim-time stepping). No DDS; hw/components binds it.
vantage_library(sim
  SOURCES
    src/coco.cpp
    src/object.cpp
    src/world.cpp
    src/world_loader.cpp
    src/world_catalog.cpp
    src/drive.cpp
    src/laser.cpp
    src/textures.cpp
    src/camera.cpp
    src/simulation.cpp
    src/render_files.cpp
  PUBLIC_LIBS vantage::base vantage::grid opencv_core
  PRIVATE_LIBS opencv_imgproc opencv_imgcodecs
)
