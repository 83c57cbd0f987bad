#pragma once
// Small synthetic worlds for the simulator tests.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/sim/world.hpp>

namespace vantage::sim::testing {

/// A rectangular room of size_x x size_y metres at `resolution`, origin (0, 0): the outermost
/// ring of cells is occupied, so the inner wall faces are at x = r, x = size_x - r,
/// y = r and y = size_y - r (r = resolution).
inline grid::OccupancyGrid room(double size_x, double size_y, double resolution = 0.05) {
  grid::GridGeometry g;
  g.origin = {0.0, 0.0};
  g.resolution = resolution;
  g.width = static_cast<int>(std::lround(size_x / resolution));
  g.height = static_cast<int>(std::lround(size_y / resolution));
  grid::OccupancyGrid map(g, grid::kFree);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (x == 0 || y == 0 || x == g.width - 1 || y == g.height - 1)
        map.at({x, y}) = grid::kOccupied;
    }
  }
  return map;
}

inline World make_world(grid::OccupancyGrid map, std::vector<SimObject> objects = {},
                        std::optional<Pose2> start = std::nullopt, double wall_height = 2.5) {
  WorldProperties p;
  p.name = "test";
  p.wall_height = wall_height;
  auto w = World::create(std::move(map), p, std::move(objects), start);
  EXPECT_TRUE(w.has_value()) << (w ? "" : w.error().message);
  return std::move(*w);
}

inline SimObject box(std::string name, std::string cls, Pose2 pose, double sx, double sy,
                     double height, double z = 0.0) {
  SimObject o;
  o.name = std::move(name);
  o.object_class = std::move(cls);
  o.pose = pose;
  o.shape = Shape::kBox;
  o.size_x = sx;
  o.size_y = sy;
  o.height = height;
  o.z = z;
  o.colour = {200, 40, 40};
  return o;
}

/// A fresh folder under the test binary's temporary directory.
inline std::filesystem::path temp_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("vantage_sim_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

/// Writes map.pgm + map.yaml of a room (PGM: 0 occupied, 254 free, 205 unknown).
inline void write_room_map(const std::filesystem::path& dir, const grid::OccupancyGrid& map) {
  const auto& g = map.geometry;
  cv::Mat img(g.height, g.width, CV_8UC1);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const auto v = map.at({x, y});
      img.at<std::uint8_t>(g.height - 1 - y, x) = v < 0 ? 205 : (v >= 65 ? 0 : 254);
    }
  }
  cv::imwrite((dir / "map.pgm").string(), img);
  write_text(
      dir / "map.yaml",
      "image: map.pgm\nresolution: " + std::to_string(g.resolution) +
          "\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
}

}  // namespace vantage::sim::testing
