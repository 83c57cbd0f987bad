#include <set>
#include <string>

#include <gtest/gtest.h>

#include <vantage/base/options.hpp>
#include <vantage/perception/detector_factory.hpp>

namespace vantage::perception {
namespace {

TEST(DetectorFactoryTest, BuildsEachBackendByName) {
  DetectorOptions o;
  o.backend = "sim";
  auto sim = make_detector(o);
  ASSERT_TRUE(sim.has_value());
  EXPECT_EQ((*sim)->backend(), "sim");

  o.backend = "saliency";
  auto saliency = make_detector(o);
  ASSERT_TRUE(saliency.has_value());
  EXPECT_EQ((*saliency)->backend(), "saliency");
}

TEST(DetectorFactoryTest, DnnWithoutModelFileIsModelNotFound) {
  DetectorOptions o;
  o.backend = "dnn";
  o.dnn.model = "/nonexistent/faster_rcnn_resnet50_coco.pb";
  o.dnn.config = "/nonexistent/faster_rcnn_resnet50_coco.pbtxt";
  o.dnn.class_names = "/nonexistent/coco.names";
  auto dnn = make_detector(o);
  ASSERT_FALSE(dnn.has_value());
  EXPECT_EQ(dnn.error().code, DetectorError::kModelNotFound);
}

TEST(DetectorFactoryTest, UnknownNameListsTheKnownOnes) {
  DetectorOptions o;
  o.backend = "yolo";
  auto r = make_detector(o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, DetectorError::kUnknownBackend);
  EXPECT_NE(r.error().message.find("saliency, dnn, sim"), std::string::npos);
}

TEST(DetectorFactoryTest, BackendOptionsAreValidated) {
  DetectorOptions o;
  o.backend = "sim";
  o.sim.max_probability = 2.0;
  auto r = make_detector(o);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, DetectorError::kInvalidOptions);
}

TEST(DetectorFactoryTest, SchemaNamesEveryOptionAsTheDetectorDeclaresIt) {
  const auto& schema = DetectorOptions::schema();
  std::set<std::string> names;
  for (const options::Field& f : schema.fields()) names.insert(f.name);
  for (const char* name : {"backend",
                           "saliency.center_sigma",
                           "saliency.surround_sigma",
                           "saliency.start_layer",
                           "saliency.stop_layer",
                           "saliency.scales_per_layer",
                           "saliency.fusion",
                           "saliency.min_contrast",
                           "saliency.image_scale",
                           "saliency.growth_thresholds",
                           "saliency.min_mean_saliency",
                           "saliency.max_blob_overlap",
                           "saliency.max_blobs_per_threshold",
                           "saliency.min_blob_area",
                           "saliency.segmentation_sigma",
                           "saliency.segmentation_k",
                           "saliency.segmentation_min_size",
                           "saliency.segment_min_overlap",
                           "saliency.segment_fallback_overlap",
                           "saliency.segment_overlap_step",
                           "saliency.max_candidate_iou",
                           "saliency.class_name",
                           "dnn.model",
                           "dnn.config",
                           "dnn.class_names",
                           "dnn.output_format",
                           "dnn.input_width",
                           "dnn.input_height",
                           "dnn.pixel_scale",
                           "dnn.network_bgr",
                           "dnn.confidence_threshold",
                           "dnn.nms_threshold",
                           "dnn.class_id_offset",
                           "sim.max_probability",
                           "sim.distance_full",
                           "sim.distance_zero",
                           "sim.angle_full",
                           "sim.angle_zero",
                           "sim.visible_zero",
                           "sim.visible_full",
                           "sim.area_zero",
                           "sim.area_full",
                           "sim.box_jitter",
                           "sim.false_positives_per_frame",
                           "sim.false_positive_classes",
                           "sim.fp_min_size",
                           "sim.fp_max_size",
                           "sim.fp_score_min",
                           "sim.fp_score_max",
                           "sim.seed"}) {
    EXPECT_TRUE(names.erase(name)) << name;
  }
  EXPECT_TRUE(names.empty()) << *names.begin();

  // The defaults are valid; only the chosen back-end is checked as a whole.
  DetectorOptions o;
  EXPECT_FALSE(schema.check_fields(o));
  EXPECT_FALSE(schema.check(o));
  o.backend = "dnn";  // no model file given
  EXPECT_TRUE(schema.check(o));
  EXPECT_EQ(o.validate().error().code, DetectorError::kInvalidOptions);
  o.backend = "saliency";
  o.sim.distance_full = 9.0;  // beyond distance_zero: not used by the saliency back-end
  EXPECT_FALSE(schema.check(o));
  o.backend = "yolo";
  const auto unknown = schema.check_fields(o);
  ASSERT_TRUE(unknown);
  EXPECT_NE(unknown->find("saliency, dnn, sim"), std::string::npos) << *unknown;
}

TEST(DetectorFactoryTest, OptionsOutsideTheirRangesAreInvalid) {
  SaliencyOptions saliency;
  saliency.image_scale = 0.01;
  const auto s = saliency.validate();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("image_scale"), std::string::npos) << s.error().message;
  DnnOptions dnn;
  dnn.model = "model.onnx";
  dnn.class_names = "coco.names";
  EXPECT_TRUE(dnn.validate());
  dnn.input_width = 0;
  EXPECT_FALSE(dnn.validate());
  SimDetectorOptions sim;
  sim.seed = 3;
  EXPECT_TRUE(sim.validate());
  sim.angle_zero = 4.0;
  EXPECT_FALSE(sim.validate());
}

}  // namespace
}  // namespace vantage::perception
