# perception: object discovery and detector back-ends, and the fusion of 2D detections into a 3D
# object map. Pure libraries (no DDS); the components binding them to topics live in components/.
#   detection  the detection types, the Detector interface and the ground-truth (sim) detector
#   saliency   the saliency-based object discovery of the object-discovery seed (VOCUS2 + FH)
#   dnn        OpenCV dnn running a user-supplied COCO detector
#   detectors  the factory choosing a back-end by name
#   fusion     voxel label fusion, fused objects, label uncertainty and view gain, evaluation
#   panorama   detection on cylindrical panoramas (needs the mapping module's panoramas)
#   planning   the nbv_labels and nbv_combined goal selectors, a planner plugin (needs the
#              planner module)
# With the framework: components/convert (messages <-> these types) and the components.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc ximgproc dnn)
add_subdirectory(detection)
add_subdirectory(saliency)
add_subdirectory(dnn)
add_subdirectory(detectors)
add_subdirectory(fusion)
# The modules are added in the order hw, mapping, planner, perception: their targets exist here.
if(TARGET vantage_panorama)
  add_subdirectory(panorama)
endif()
if(TARGET vantage_planner)
  add_subdirectory(planning)
endif()
if(VANTAGE_BUILD_FRAMEWORK)
  add_subdirectory(components/convert)
endif()
if(VANTAGE_BUILD_FRAMEWORK AND TARGET vantage_perception_panorama)
  add_subdirectory(components)
endif()
