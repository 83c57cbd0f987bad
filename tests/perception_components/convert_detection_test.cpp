#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include <vantage/convert/geometry.hpp>
#include <vantage/perception/convert/detection.hpp>

namespace vantage::convert {
namespace {

TEST(DetectionConversionTest, Detection2DArrayRoundTripKeepsBoxesClassesAndScores) {
  std::vector<perception::Detection> in(2);
  in[0].box = {10.0, 20.0, 30.0, 40.0};
  in[0].class_name = "chair";
  in[0].score = 0.8;
  in[1].box = {700.5, 3.25, 19.5, 8.0};
  in[1].class_name = "tv";
  in[1].score = 0.4;
  std_msgs::msg::Header header;
  header.stamp(to_time_msg(Time::from_seconds(12.5)));
  header.frame_id("map");
  const auto msg = to_message(in, header, "7-");
  ASSERT_EQ(msg.detections().size(), 2u);
  EXPECT_EQ(msg.header().frame_id(), "map");
  EXPECT_EQ(from_msg(msg.header().stamp()), Time::from_seconds(12.5));
  EXPECT_EQ(msg.detections()[0].id(), "7-0");
  EXPECT_EQ(msg.detections()[1].id(), "7-1");
  EXPECT_DOUBLE_EQ(msg.detections()[0].bbox().center().position().x(), 25.0);
  EXPECT_DOUBLE_EQ(msg.detections()[0].bbox().center().position().y(), 40.0);
  EXPECT_EQ(from_msg(msg.detections()[1].header().stamp()), Time::from_seconds(12.5));
  const auto out = from_message(msg);
  ASSERT_EQ(out.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_DOUBLE_EQ(out[i].box.x_min, in[i].box.x_min);
    EXPECT_DOUBLE_EQ(out[i].box.y_min, in[i].box.y_min);
    EXPECT_DOUBLE_EQ(out[i].box.width, in[i].box.width);
    EXPECT_DOUBLE_EQ(out[i].box.height, in[i].box.height);
    EXPECT_EQ(out[i].class_name, in[i].class_name);
    EXPECT_DOUBLE_EQ(out[i].score, in[i].score);
    EXPECT_EQ(out[i].truth_id, -1);
  }
}

TEST(DetectionConversionTest, TheBestScoredHypothesisGivesTheClass) {
  vision_msgs::msg::Detection2DArray msg;
  vision_msgs::msg::Detection2D d;
  for (const auto& [name, score] :
       {std::pair{"cup", 0.3}, std::pair{"bowl", 0.6}, std::pair{"vase", 0.5}}) {
    vision_msgs::msg::ObjectHypothesisWithPose h;
    h.hypothesis().class_id(name);
    h.hypothesis().score(score);
    d.results().push_back(h);
  }
  msg.detections().push_back(d);
  msg.detections().push_back(vision_msgs::msg::Detection2D{});
  const auto out = from_message(msg);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].class_name, "bowl");
  EXPECT_DOUBLE_EQ(out[0].score, 0.6);
  EXPECT_EQ(out[1].class_name, "");
  EXPECT_DOUBLE_EQ(out[1].score, 0.0);
}

TEST(DetectionConversionTest, GroundTruthViewAndWorldBox) {
  vantage_msgs::msg::ObjectInView m;
  m.id("chair_2");
  m.class_name("chair");
  m.visible_x(5);
  m.visible_y(6);
  m.visible_width(70);
  m.visible_height(80);
  m.full_x(0);
  m.full_width(100);
  m.pixel_area(4321);
  m.unoccluded_fraction(0.75);
  m.distance(2.5);
  m.view_angle(std::numeric_limits<double>::quiet_NaN());
  m.center_x(1.0);
  m.center_y(2.0);
  m.center_z(0.4);
  m.yaw(0.3);
  m.size_x(0.5);
  m.size_y(0.6);
  m.size_z(0.8);
  const perception::ObjectInView v = view_from_message(m, 4);
  EXPECT_EQ(v.id, 4);
  EXPECT_EQ(v.class_name, "chair");
  EXPECT_DOUBLE_EQ(v.box.x_min, 5);
  EXPECT_DOUBLE_EQ(v.box.width, 70);
  EXPECT_DOUBLE_EQ(v.box.height, 80);
  EXPECT_DOUBLE_EQ(v.pixel_area, 4321);
  EXPECT_DOUBLE_EQ(v.visible_fraction, 0.75);
  EXPECT_DOUBLE_EQ(v.distance, 2.5);
  EXPECT_TRUE(std::isnan(v.view_angle));
  const perception::Box3 b = world_box_from_message(m);
  EXPECT_EQ(b.center, Eigen::Vector3d(1.0, 2.0, 0.4));
  EXPECT_EQ(b.size, Eigen::Vector3d(0.5, 0.6, 0.8));
  EXPECT_DOUBLE_EQ(b.yaw, 0.3);
}

std::vector<perception::FusedObject> two_objects() {
  std::vector<perception::FusedObject> objects(2);
  objects[0].id = 3;
  objects[0].class_name = "chair";
  objects[0].confidence = 0.7;
  objects[0].class_fraction = 0.9;
  objects[0].box.center = {1.0, 2.0, 0.45};
  objects[0].box.size = {0.4, 0.5, 0.9};
  objects[0].box.yaw = 0.5;
  objects[0].view_ids = {1, 4};
  objects[0].detections = 3;
  objects[0].voxels = 120;
  objects[1].id = 8;
  objects[1].class_name = "tv";
  objects[1].confidence = 0.3;
  objects[1].view_ids = {2};
  return objects;
}

TEST(DetectionConversionTest, FusedObjectsAsDetection3DArray) {
  const auto objects = two_objects();
  const auto msg = to_detection3d_message(objects, Time::from_seconds(3), "map");
  EXPECT_EQ(msg.header().frame_id(), "map");
  ASSERT_EQ(msg.detections().size(), 2u);
  const auto& d = msg.detections()[0];
  EXPECT_EQ(d.id(), "3");
  ASSERT_EQ(d.results().size(), 1u);
  EXPECT_EQ(d.results()[0].hypothesis().class_id(), "chair");
  EXPECT_DOUBLE_EQ(d.results()[0].hypothesis().score(), 0.7);
  EXPECT_DOUBLE_EQ(d.bbox().center().position().x(), 1.0);
  EXPECT_DOUBLE_EQ(d.bbox().center().position().z(), 0.45);
  EXPECT_NEAR(to_pose2(d.bbox().center()).yaw, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(d.bbox().size().y(), 0.5);
  EXPECT_EQ(msg.detections()[1].id(), "8");
}

TEST(DetectionConversionTest, FusedObjectsCarryTheirViewsAndCounts) {
  const auto objects = two_objects();
  const auto msg = to_fused_objects_message(objects, Time::from_seconds(3), "map");
  ASSERT_EQ(msg.objects().size(), 2u);
  const auto& o = msg.objects()[0];
  EXPECT_EQ(o.id(), "3");
  EXPECT_EQ(o.class_name(), "chair");
  EXPECT_EQ(o.capture_ids(), (std::vector<std::uint64_t>{1, 4}));
  EXPECT_EQ(o.detections(), 3u);
  EXPECT_EQ(o.voxels(), 120u);
  EXPECT_DOUBLE_EQ(o.class_fraction(), 0.9);
  EXPECT_DOUBLE_EQ(o.bbox().size().z(), 0.9);
  EXPECT_EQ(msg.objects()[1].capture_ids(), (std::vector<std::uint64_t>{2}));
}

}  // namespace
}  // namespace vantage::convert
