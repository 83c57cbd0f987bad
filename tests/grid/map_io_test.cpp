#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <vantage/grid/image_io.hpp>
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

TEST_F(MapIoTest, SavedImageIsABinaryPgmInMapSaverValues) {
  GridGeometry g;
  g.resolution = 0.1;
  g.width = 3;
  g.height = 2;
  OccupancyGrid grid(g, kUnknown);
  grid.at({0, 1}) = kOccupied;  // top-left pixel
  grid.at({1, 1}) = kFree;
  grid.at({2, 0}) = 50;  // neither free nor occupied: unknown in a trinary map
  ASSERT_TRUE(save_map(grid, dir_ / "m").has_value());
  std::ifstream f(dir_ / "m.pgm", std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  ASSERT_GE(bytes.size(), 6u);
  EXPECT_EQ(bytes.substr(0, 3), "P5\n");
  const std::string pixels = bytes.substr(bytes.size() - 6);
  EXPECT_EQ(pixels, (std::string{'\x00', '\xfe', '\xcd', '\xcd', '\xcd', '\xcd'}));
}

TEST_F(MapIoTest, LoadsAnAsciiPgmMap) {
  // Trinary with the default thresholds: 0 occupied, 254 free, 205 unknown; row 0 is the top.
  write("m.pgm", "P2\n# hand written\n3 2\n255\n0 254 205\n254 254 0\n");
  write("m.yaml", "image: m.pgm\nresolution: 0.05\norigin: [1.0, 2.0, 0.0]\n");
  auto loaded = load_map(dir_ / "m.yaml");
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  const OccupancyGrid& m = loaded->grid;
  ASSERT_EQ(m.geometry.width, 3);
  ASSERT_EQ(m.geometry.height, 2);
  EXPECT_EQ(m.at({0, 1}), kOccupied);
  EXPECT_EQ(m.at({1, 1}), kFree);
  EXPECT_EQ(m.at({2, 1}), kUnknown);
  EXPECT_EQ(m.at({0, 0}), kFree);
  EXPECT_EQ(m.at({2, 0}), kOccupied);
}

TEST_F(MapIoTest, LoadsAnEightBitGreyPngMapInScaleMode) {
  GreyImage img(2, 1);
  img.at(0, 0) = 0;    // p = 1: occupied
  img.at(1, 0) = 153;  // p = 0.4: between the thresholds, lround(99 (0.4 - 0.196) / 0.454) = 44
  ASSERT_TRUE(write_png(img, dir_ / "m.png").has_value());
  write("m.yaml", "image: m.png\nresolution: 0.05\norigin: [0, 0, 0]\nmode: scale\n");
  auto loaded = load_map(dir_ / "m.yaml");
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->grid.at({0, 0}), kOccupied);
  EXPECT_EQ(loaded->grid.at({1, 0}), 44);
}

TEST_F(MapIoTest, CorruptImageIsReportedWithItsPath) {
  write("m.pgm", "P5\n10 10\n255\nabc");
  write("m.yaml", "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  auto loaded = load_map(dir_ / "m.yaml");
  ASSERT_FALSE(loaded.has_value());
  EXPECT_EQ(loaded.error().code, MapIoError::kImageMissing);
  EXPECT_NE(loaded.error().message.find("m.pgm"), std::string::npos) << loaded.error().message;
  EXPECT_NE(loaded.error().message.find("truncated"), std::string::npos) << loaded.error().message;
  EXPECT_NE(loaded.error().message.find("m.yaml:1"), std::string::npos) << loaded.error().message;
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
