#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/perception/objects.hpp>

namespace vantage::perception {
namespace {

std::vector<VoxelKey> block(VoxelKey lo, VoxelKey hi) {
  std::vector<VoxelKey> keys;
  for (int x = lo.x; x <= hi.x; ++x) {
    for (int y = lo.y; y <= hi.y; ++y) {
      for (int z = lo.z; z <= hi.z; ++z) keys.push_back({x, y, z});
    }
  }
  return keys;
}

LabelMap make_map() {
  auto map = LabelMap::create(FusionOptions());
  EXPECT_TRUE(map.has_value());
  return std::move(*map);
}

TEST(ObjectsTest, BoxIsTheBoundsOfTheObjectsVoxels) {
  LabelMap map = make_map();
  map.integrate_voxels(1, "chair", 0.9, block({10, 0, 0}, {12, 1, 3}));
  const auto objects = extract_objects(map, ObjectOptions());
  ASSERT_EQ(objects.size(), 1u);
  const FusedObject& o = objects[0];
  EXPECT_EQ(o.class_name, "chair");
  EXPECT_EQ(o.voxels, 24u);
  EXPECT_TRUE(o.box.center.isApprox(Eigen::Vector3d(0.575, 0.05, 0.1), 1e-12));
  EXPECT_TRUE(o.box.size.isApprox(Eigen::Vector3d(0.15, 0.1, 0.2), 1e-12));
  EXPECT_DOUBLE_EQ(o.box.yaw, 0.0);
  EXPECT_NEAR(o.confidence, 0.3, 1e-6);
  EXPECT_EQ(o.view_ids, (std::vector<std::int64_t>{1}));
  EXPECT_EQ(o.detections, 1);
}

TEST(ObjectsTest, ClassIsTheOneWithTheHighestSummedScore) {
  LabelMap map = make_map();
  const auto voxels = block({0, 0, 0}, {4, 4, 0});
  map.integrate_voxels(1, "chair", 0.9, voxels);
  map.integrate_voxels(2, "couch", 0.5, voxels);
  map.integrate_voxels(3, "couch", 0.6, voxels);
  const auto objects = extract_objects(map, ObjectOptions());
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].class_name, "couch");
  EXPECT_NEAR(objects[0].class_fraction, 1.1 / 2.0, 1e-12);
  EXPECT_EQ(objects[0].views(), 3);
  EXPECT_NEAR(objects[0].confidence, 0.7, 1e-6);  // 0.3 + 2 * 0.2
}

TEST(ObjectsTest, NearbyLabelsOfOneClassAreOneObject) {
  LabelMap map = make_map();
  // Two labels 2 voxels (0.1 m) apart: the second overlaps none of the first, so it is new.
  const auto a = map.integrate_voxels(1, "chair", 1.0, block({0, 0, 0}, {9, 3, 3}));
  const auto b = map.integrate_voxels(2, "chair", 1.0, block({11, 0, 0}, {20, 3, 3}));
  ASSERT_EQ(b.rule, FusionRule::kNewLabel);
  auto objects = extract_objects(map, ObjectOptions());
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].labels, (std::vector<LabelId>{a.label, b.label}));
  EXPECT_EQ(objects[0].id, a.label);
  EXPECT_EQ(objects[0].view_ids, (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(objects[0].voxels, 10u * 16u + 10u * 16u);

  ObjectOptions no_merge;
  no_merge.merge_distance = 0.0;
  EXPECT_EQ(extract_objects(map, no_merge).size(), 2u);
}

TEST(ObjectsTest, FartherOrOtherClassLabelsStaySeparate) {
  LabelMap map = make_map();
  map.integrate_voxels(1, "chair", 1.0, block({0, 0, 0}, {9, 3, 3}));
  map.integrate_voxels(2, "chair", 1.0, block({12, 0, 0}, {20, 3, 3}));  // 0.15 m away
  map.integrate_voxels(3, "tv", 1.0, block({0, 4, 0}, {9, 7, 3}));       // touching, other class
  EXPECT_EQ(extract_objects(map, ObjectOptions()).size(), 3u);
}

TEST(ObjectsTest, SmallWeakOrSingleViewObjectsCanBeFilteredOut) {
  LabelMap map = make_map();
  map.integrate_voxels(1, "cup", 1.0, block({0, 0, 0}, {1, 1, 1}));  // 8 voxels
  map.integrate_voxels(1, "chair", 1.0, block({50, 0, 0}, {54, 4, 4}));
  map.integrate_voxels(2, "chair", 1.0, block({50, 0, 0}, {54, 4, 4}));
  ObjectOptions o;
  EXPECT_EQ(extract_objects(map, o).size(), 1u);  // the cup has fewer than 10 voxels
  o.min_voxels = 1;
  EXPECT_EQ(extract_objects(map, o).size(), 2u);
  o.min_views = 2;
  auto objects = extract_objects(map, o);
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].class_name, "chair");
  o.min_views = 1;
  o.min_confidence = 0.4;  // the cup is at 0.3, the chair at 0.5
  EXPECT_EQ(extract_objects(map, o).size(), 1u);
  o.min_voxels = 0;
  EXPECT_FALSE(o.validate().has_value());
}

TEST(ObjectsTest, JsonListsEveryObjectWithItsFields) {
  LabelMap map = make_map();
  map.integrate_voxels(1, "chair", 1.0, block({0, 0, 0}, {4, 4, 4}));
  map.integrate_voxels(2, "chair", 1.0, block({0, 0, 0}, {4, 4, 4}));
  map.integrate_voxels(3, "say \"hi\"", 1.0, block({100, 0, 0}, {104, 4, 4}));
  const auto objects = extract_objects(map, ObjectOptions());
  const std::string json = objects_to_json(objects);
  EXPECT_NE(json.find("\"class\": \"chair\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"views\": 2, \"view_ids\": [1, 2]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"center\": [0.1250, 0.1250, 0.1250]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"class\": \"say \\\"hi\\\"\""), std::string::npos) << json;
  EXPECT_EQ(objects_to_json({}), "{\n  \"objects\": []\n}\n");
}

TEST(ObjectsTest, WriteObjectsJsonWritesTheFileOrReportsThePath) {
  LabelMap map = make_map();
  map.integrate_voxels(1, "chair", 1.0, block({0, 0, 0}, {4, 4, 4}));
  const auto objects = extract_objects(map, ObjectOptions());
  const auto path = std::filesystem::path(VANTAGE_BINARY_DIR) / "test_tmp" / "objects_test.json";
  std::filesystem::create_directories(path.parent_path());
  ASSERT_TRUE(write_objects_json(path, objects).has_value());
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), objects_to_json(objects));
  std::filesystem::remove(path);

  const auto bad = write_objects_json("/nonexistent/dir/objects.json", objects);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, FusionError::kWrite);
  EXPECT_NE(bad.error().message.find("/nonexistent/dir/objects.json"), std::string::npos);
}

}  // namespace
}  // namespace vantage::perception
