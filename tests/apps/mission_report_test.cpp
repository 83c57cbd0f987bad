#include "mission_report.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <vantage/grid/map_io.hpp>

namespace vantage::cli {
namespace {

class TempFolder {
 public:
  TempFolder() {
    path_ = std::filesystem::temp_directory_path() /
            ("vantage_report_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(path_);
  }
  ~TempFolder() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

perception::FusedObject fused(perception::LabelId id, const std::string& cls,
                              const Eigen::Vector3d& center, const Eigen::Vector3d& size,
                              std::vector<std::int64_t> views) {
  perception::FusedObject f;
  f.id = id;
  f.class_name = cls;
  f.box = {center, size, 0.0};
  f.confidence = 0.5;
  f.view_ids = std::move(views);
  return f;
}

MissionRecord two_room_mission() {
  MissionRecord r;
  r.settings = {"two_rooms", 2, "csqmi", 8, 7, "sim"};
  grid::GridGeometry g;
  g.origin = {-1.0, -1.0};
  g.resolution = 0.1;
  g.width = 40;
  g.height = 20;
  r.map = grid::OccupancyGrid(g);
  // 300 known cells: 250 free, 50 occupied.
  for (int i = 0; i < 300; ++i) r.map.cells[static_cast<std::size_t>(i)] = i < 250 ? 0 : 100;
  add_path_pose(r, {0.0, 0.0, 0.0});
  add_path_pose(r, {3.0, 0.0, 0.0});
  add_path_pose(r, {3.0, 4.0, std::numbers::pi / 2});
  r.captures = {{1, {0.0, 0.0, 0.0}, 30.0}, {2, {3.0, 4.0, 1.0}, 95.5}};
  r.collisions = 1;
  r.localization_errors_m = {0.0, 0.03, 0.04};
  r.localization_yaw_errors_rad = {0.0, 0.02, 0.0};
  r.stop_reason = "information_exhausted";
  r.sim_time_s = 120.0;
  r.wall_time_s = 9.5;
  r.truth = {{"chair_1", "chair", {{1.0, 1.0, 0.45}, {0.5, 0.5, 0.9}, 0.0}},
             {"tv_1", "tv", {{2.0, 0.5, 1.05}, {0.08, 1.0, 0.6}, std::numbers::pi / 2}},
             {"bed_1", "bed", {{0.0, 0.8, 0.3}, {2.0, 1.6, 0.6}, 0.0}}};
  r.fused = {fused(4, "chair", {1.02, 1.0, 0.45}, {0.5, 0.45, 0.9}, {1, 2}),
             // The TV seen as a box three voxels thick: IoU < 0.25, centre on the screen.
             fused(9, "tv", {2.0, 0.52, 1.1}, {1.1, 0.2, 0.9}, {2}),
             fused(12, "couch", {0.0, 0.8, 0.3}, {2.0, 1.6, 0.6}, {1})};
  return r;
}

TEST(MissionReportTest, PathLengthAddsTheStraightSegments) {
  const MissionRecord r = two_room_mission();
  EXPECT_DOUBLE_EQ(r.path_length_m, 7.0);
  EXPECT_EQ(r.path.size(), 3u);
}

TEST(MissionReportTest, ExploredAreaCountsFreeAndOccupiedCells) {
  EXPECT_NEAR(explored_area_m2(two_room_mission().map), 3.0, 1e-9);
}

TEST(MissionReportTest, SummaryCountsMatchedMissedAndFalseObjects) {
  TempFolder folder;
  const MissionRecord r = two_room_mission();
  auto eval = write_mission_report(r, folder.path());
  ASSERT_TRUE(eval.has_value()) << eval.error().message;
  const YAML::Node s = YAML::LoadFile((folder.path() / "summary.json").string());
  EXPECT_EQ(s["world"].as<std::string>(), "two_rooms");
  EXPECT_EQ(s["trial"].as<int>(), 2);
  EXPECT_EQ(s["planner"].as<std::string>(), "csqmi");
  EXPECT_EQ(s["bins"].as<int>(), 8);
  EXPECT_EQ(s["seed"].as<int>(), 7);
  EXPECT_EQ(s["panoramas"].as<int>(), 2);
  EXPECT_DOUBLE_EQ(s["path_length_m"].as<double>(), 7.0);
  EXPECT_DOUBLE_EQ(s["explored_area_m2"].as<double>(), 3.0);
  EXPECT_EQ(s["stop_reason"].as<std::string>(), "information_exhausted");
  EXPECT_EQ(s["collisions"].as<int>(), 1);
  EXPECT_EQ(s["localization_samples"].as<int>(), 3);
  EXPECT_NEAR(s["localization_rms_m"].as<double>(), std::sqrt((0.0009 + 0.0016) / 3.0), 1e-6);
  EXPECT_DOUBLE_EQ(s["localization_max_m"].as<double>(), 0.04);
  EXPECT_NEAR(s["localization_rms_yaw_rad"].as<double>(), std::sqrt(0.0004 / 3.0), 1e-6);
  ASSERT_EQ(s["captures"].size(), 2u);
  EXPECT_DOUBLE_EQ(s["captures"][1]["time_s"].as<double>(), 95.5);
  // chair by IoU, the thin TV by its centre; the bed was fused as a couch: a false object and a
  // missed one.
  EXPECT_EQ(s["objects_in_world"].as<int>(), 3);
  EXPECT_EQ(s["objects_detected"].as<int>(), 2);
  EXPECT_EQ(s["false_objects"].as<int>(), 1);
  EXPECT_NEAR(s["precision"].as<double>(), 2.0 / 3.0, 1e-5);
  EXPECT_NEAR(s["recall"].as<double>(), 2.0 / 3.0, 1e-5);
  // By IoU alone the thin TV is missed.
  EXPECT_EQ(s["objects_detected_iou"].as<int>(), 1);
  EXPECT_NEAR(s["precision_iou"].as<double>(), 1.0 / 3.0, 1e-5);
  EXPECT_NEAR(s["recall_iou"].as<double>(), 1.0 / 3.0, 1e-5);
  const YAML::Node objects = s["objects"];
  ASSERT_EQ(objects.size(), 3u);
  EXPECT_EQ(objects[0]["id"].as<std::string>(), "chair_1");
  EXPECT_TRUE(objects[0]["found"].as<bool>());
  EXPECT_EQ(objects[0]["fused_id"].as<int>(), 4);
  EXPECT_EQ(objects[0]["panoramas"].as<std::vector<int>>(), (std::vector<int>{1, 2}));
  EXPECT_TRUE(objects[1]["found"].as<bool>());
  EXPECT_FALSE(objects[2]["found"].as<bool>());
  EXPECT_TRUE(objects[2]["fused_id"].IsNull());
}

TEST(MissionReportTest, WritesTheMapTheDrawingAndTheObjects) {
  TempFolder folder;
  const MissionRecord r = two_room_mission();
  ASSERT_TRUE(write_mission_report(r, folder.path()).has_value());
  auto map = grid::load_map(folder.path() / "angle_grid.yaml");
  ASSERT_TRUE(map.has_value()) << map.error().message;
  EXPECT_EQ(map->grid.cells, r.map.cells);
  const cv::Mat png = cv::imread((folder.path() / "map.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, r.map.geometry.width * 4);
  EXPECT_EQ(png.rows, r.map.geometry.height * 4);
  const YAML::Node objects = YAML::LoadFile((folder.path() / "objects.json").string());
  EXPECT_EQ(objects["objects"].size(), 3u);
}

TEST(MissionReportTest, UnwritableFolderIsAnErrorNamingIt) {
  TempFolder folder;
  std::filesystem::create_directories(folder.path());
  const auto blocker = folder.path() / "file";
  { std::ofstream(blocker) << "x"; }
  auto r = write_mission_report(two_room_mission(), blocker / "run");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find(blocker.string()), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace vantage::cli
