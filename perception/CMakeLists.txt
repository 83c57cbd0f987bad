# perception: object discovery and detector back-ends, and the fusion of 2D detections into a 3D
# object map. Pure libraries (no DDS); framework adapters live under components/ later.
#   detection  the detection types, the Detector interface and the ground-truth (sim) detector
#   saliency   the saliency-based object discovery of the object-discovery seed (VOCUS2 + FH)
#   dnn        OpenCV dnn running a user-supplied COCO detector
#   detectors  the factory choosing a back-end by name
#   fusion     voxel label fusion, fused objects, label uncertainty and view gain, evaluation
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc ximgproc dnn)
add_subdirectory(detection)
add_subdirectory(saliency)
add_subdirectory(dnn)
add_subdirectory(detectors)
add_subdirectory(fusion)
