#include <string>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vantage::perception
