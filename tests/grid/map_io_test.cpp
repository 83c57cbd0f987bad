#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <vantage/grid/map_io.hpp>

namespace vantage::grid {
namespace {

class MapIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("vantage_map_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::filesystem::path dir_;
};

TEST_F(MapIoTest, SaveThenLoadRoundTrips) {
  GridGeometry g;
  g.origin = {-1.5, 2.0};
  g.resolution = 0.05;
  g.width = 7;
  g.height = 4;
  OccupancyGrid grid(g, kUnknown);
  grid.at({0, 0}) = kOccupied;  // lower-left
  grid.at({6, 3}) = kFree;      // upper-right
  grid.at({3, 1}) = kFree;
  ASSERT_TRUE(save_map(grid, dir_ / "m").has_value());
  auto loaded = load_map(dir_ / "m.yaml");
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->grid.geometry, g);
  EXPECT_EQ(loaded->grid.cells, grid.cells);
}

TEST_F(MapIoTest, MissingImageNamesTheImage) {
  write("m.yaml", "image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  auto loaded = load_map(dir_ / "m.yaml");
  ASSERT_FALSE(loaded.has_value());
  EXPECT_EQ(loaded.error().code, MapIoError::kImageMissing);
  EXPECT_NE(loaded.error().message.find("nothere.pgm"), std::string::npos);
}

TEST_F(MapIoTest, UnknownKeyIsRejected) {
  write("m.yaml", "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nresolutoin: 1\n");
  auto loaded = load_map(dir_ / "m.yaml");
  ASSERT_FALSE(loaded.has_value());
  EXPECT_EQ(loaded.error().code, MapIoError::kYaml);
  EXPECT_NE(loaded.error().message.find("m.yaml:4"), std::string::npos) << loaded.error().message;
}

TEST_F(MapIoTest, BadOriginIsRejected) {
  write("m.yaml", "image: m.pgm\nresolution: 0.05\norigin: [0, 0]\n");
  auto loaded = load_map(dir_ / "m.yaml");
  ASSERT_FALSE(loaded.has_value());
  EXPECT_NE(loaded.error().message.find("origin"), std::string::npos);
}

TEST(MapIoDataTest, LoadsTheShippedIntelLabMap) {
  const std::filesystem::path yaml =
      std::filesystem::path(VANTAGE_SOURCE_DIR) / "config/worlds/intel_lab/map.yaml";
  if (!std::filesystem::exists(yaml)) GTEST_SKIP() << "world not shipped yet";
  auto loaded = load_map(yaml);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->grid.geometry.width, 888);
  EXPECT_EQ(loaded->grid.geometry.height, 848);
}

}  // namespace
}  // namespace vantage::grid
