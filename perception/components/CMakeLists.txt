# The perception components: the detector on panoramas and the fusion into the 3D object map.
vantage_component_library(vantage_perception_components
  SOURCES detector_component.cpp fusion_component.cpp
  CLASSES vantage::perception::DetectorNode vantage::perception::FusionNode
  LIBS vantage::detectors vantage::fusion vantage::perception_panorama vantage::convert
       vantage::mapping_convert vantage::perception_convert fmt::fmt
)
