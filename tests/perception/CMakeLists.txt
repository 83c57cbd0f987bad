vantage_test(vantage_perception_detection_test
  SOURCES
    sim_detector_test.cpp
    saliency_test.cpp
    dnn_detector_test.cpp
    detector_factory_test.cpp
    tiny_onnx.cpp
  LIBS vantage::detectors opencv_core opencv_imgproc)

vantage_test(vantage_perception_fusion_test
  SOURCES
    label_map_test.cpp
    projection_test.cpp
    objects_test.cpp
    label_uncertainty_test.cpp
    evaluation_test.cpp
  LIBS vantage::fusion)
