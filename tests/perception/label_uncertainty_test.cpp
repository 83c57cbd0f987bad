#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/perception/label_uncertainty.hpp>

namespace vantage::perception {
namespace {

// A 10 m x 10 m grid at 0.1 m with its origin at (-5, -5), all free.
grid::OccupancyGrid free_grid() {
  grid::GridGeometry g;
  g.origin = {-5.0, -5.0};
  g.resolution = 0.1;
  g.width = 100;
  g.height = 100;
  return grid::OccupancyGrid(g, grid::kFree);
}

LabelMap make_map(double initial = 0.3) {
  FusionOptions o;
  o.initial_confidence = initial;
  o.deletion_threshold = 0.05;
  auto map = LabelMap::create(o);
  EXPECT_TRUE(map.has_value());
  return std::move(*map);
}

// Marks every column of the grid as seen by the camera.
void observe_everything(LabelMap& map, const grid::GridGeometry& g) {
  std::vector<Eigen::Vector3d> points;
  for (double x = g.origin.x() + 0.025; x < g.max_corner().x(); x += 0.05) {
    for (double y = g.origin.y() + 0.025; y < g.max_corner().y(); y += 0.05) {
      points.emplace_back(x, y, 0.0);
    }
  }
  map.observe(points);
}

double binary_entropy_bits(double p) {
  return -(p * std::log2(p) + (1 - p) * std::log2(1 - p));
}

TEST(LabelUncertaintyTest, VoxelUncertaintyIsTheNormalisedLabelEntropy) {
  LabelMap map = make_map(0.3);
  const auto voxels = std::vector<VoxelKey>{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  map.integrate_voxels(1, "chair", 1.0, voxels);
  EXPECT_NEAR(voxel_uncertainty(*map.find({0, 0, 0})), binary_entropy_bits(0.3), 1e-6);
  // 0.3 -> 0.5: maximal uncertainty.
  map.integrate_voxels(2, "chair", 1.0, voxels);
  EXPECT_NEAR(voxel_uncertainty(*map.find({0, 0, 0})), 1.0, 1e-6);
  // ... -> 0.9 -> 1.0 (capped): certain.
  for (int i = 0; i < 3; ++i) map.integrate_voxels(3 + i, "chair", 1.0, voxels);
  EXPECT_NEAR(voxel_uncertainty(*map.find({0, 0, 0})), 0.0, 1e-6);
}

TEST(LabelUncertaintyTest, TwoEquallyConfidentLabelsAreMaximallyUncertain) {
  LabelMap map = make_map(0.5);
  map.integrate_voxels(1, "chair", 1.0, std::vector<VoxelKey>{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}});
  // 3 of 100 voxels labelled (< 5%): a second label on the shared voxels.
  std::vector<VoxelKey> second = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  for (int i = 3; i < 100; ++i) second.push_back({i, 5, 0});
  map.integrate_voxels(2, "tv", 1.0, second);
  const VoxelLabels* v = map.find({1, 0, 0});
  ASSERT_EQ(v->size(), 2u);
  EXPECT_NEAR(voxel_uncertainty(*v), 1.0, 1e-6);
}

TEST(LabelUncertaintyTest, UnseenCellsAreMaximallyUncertainSeenOnesCarryTheirLabels) {
  const grid::OccupancyGrid grid = free_grid();
  LabelMap map = make_map(0.3);
  EXPECT_EQ(label_uncertainty_map(map, grid.geometry).values,
            std::vector<float>(grid.geometry.cell_count(), 1.0f));
  const std::vector<Eigen::Vector3d> seen = {{0.01, 0.01, 0.0}, {1.01, 1.01, 0.5}};
  map.observe(seen);
  map.integrate_voxels(1, "chair", 1.0,
                       std::vector<VoxelKey>{{20, 20, 5}, {20, 20, 6}, {21, 20, 5}});
  const auto u = label_uncertainty_map(map, grid.geometry);
  EXPECT_FLOAT_EQ(u.at(grid.geometry.cell_at({0.01, 0.01})), 0.0f);
  EXPECT_NEAR(u.at(grid.geometry.cell_at({1.01, 1.01})), binary_entropy_bits(0.3), 1e-6);
  EXPECT_FLOAT_EQ(u.at(grid.geometry.cell_at({2.0, 2.0})), 1.0f);
  EXPECT_FLOAT_EQ(u.value_or_unseen({-1, 0}), 1.0f);
}

TEST(LabelUncertaintyTest, UnobstructedUnseenViewGainIsTheAnnulusArea) {
  const grid::OccupancyGrid grid = free_grid();
  LabelMap map = make_map();
  const ViewGainOptions o;  // 360 deg, 0.8 .. 3.5 m
  const double gain = label_information_gain({0.03, -0.07, 0.4}, map, grid, o);
  EXPECT_NEAR(gain, std::numbers::pi * (3.5 * 3.5 - 0.8 * 0.8), 1e-6);
  ViewGainOptions narrow = o;
  narrow.hfov = std::numbers::pi / 3;
  EXPECT_NEAR(label_information_gain({0.0, 0.0, 0.0}, map, grid, narrow),
              std::numbers::pi / 6 * (3.5 * 3.5 - 0.8 * 0.8), 1e-6);
}

TEST(LabelUncertaintyTest, AWallStopsTheViewAfterItsSurface) {
  grid::OccupancyGrid grid = free_grid();
  for (int y = 0; y < grid.geometry.height; ++y) {
    grid.at(grid.geometry.cell_at({2.05, grid.geometry.center({0, y}).y()})) = grid::kOccupied;
  }
  LabelMap map = make_map();
  ViewGainOptions o;
  o.hfov = 0.1;  // nearly parallel rays hitting the wall cell x in [2.0, 2.1)
  const double gain = label_information_gain({0.0, 0.0, 0.0}, map, grid, o);
  const double expected = 0.5 * o.hfov * (2.1 * 2.1 - 0.8 * 0.8);
  EXPECT_NEAR(gain, expected, 0.01 * expected);
  // Looking away from the wall sees the full range.
  const double away = label_information_gain({0.0, 0.0, std::numbers::pi}, map, grid, o);
  EXPECT_NEAR(away, 0.5 * o.hfov * (3.5 * 3.5 - 0.8 * 0.8), 1e-9);
}

TEST(LabelUncertaintyTest, ViewsOfUncertainLabelsScoreAboveViewsOfSeenSpace) {
  grid::OccupancyGrid grid = free_grid();
  LabelMap map = make_map(0.5);
  observe_everything(map, grid.geometry);
  // An object at (2, 0) with a maximally uncertain label.
  std::vector<VoxelKey> object;
  for (int x = 40; x < 44; ++x) {
    for (int y = -2; y < 2; ++y) object.push_back({x, y, 5});
  }
  map.integrate_voxels(1, "chair", 1.0, object);
  const auto u = label_uncertainty_map(map, grid.geometry);
  ViewGainOptions o;
  o.hfov = 1.0;
  const double facing = label_information_gain({0.0, 0.0, 0.0}, u, grid, o);
  const double away = label_information_gain({0.0, 0.0, std::numbers::pi}, u, grid, o);
  EXPECT_GT(facing, 0.0);
  EXPECT_DOUBLE_EQ(away, 0.0);
  // A wall between the candidate and the object hides it.
  for (int y = 0; y < grid.geometry.height; ++y) {
    grid.at({grid.geometry.cell_at({1.0, 0.0}).x, y}) = grid::kOccupied;
  }
  EXPECT_DOUBLE_EQ(label_information_gain({0.0, 0.0, 0.0}, u, grid, o), 0.0);
}

TEST(LabelUncertaintyTest, CombinedGainsNormaliseEachTermAndWeightThem) {
  const std::vector<double> labels = {2.0, 4.0, 0.0};
  const std::vector<double> lines = {10.0, 0.0, 5.0};
  const auto c = combined_gains(labels, lines, 0.25);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_DOUBLE_EQ(c[0], 0.25 * 0.5 + 0.75 * 1.0);
  EXPECT_DOUBLE_EQ(c[1], 0.25 * 1.0);
  EXPECT_DOUBLE_EQ(c[2], 0.75 * 0.5);
  const std::vector<double> zeros = {0.0, 0.0, 0.0};
  EXPECT_EQ(combined_gains(zeros, lines, 1.0), zeros);
}

TEST(LabelUncertaintyTest, GainOptionsAreValidated) {
  ViewGainOptions o;
  o.min_range = 4.0;
  EXPECT_FALSE(o.validate().has_value());
  o = ViewGainOptions();
  o.hfov = 7.0;
  EXPECT_FALSE(o.validate().has_value());
  EXPECT_TRUE(ViewGainOptions().validate().has_value());
}

}  // namespace
}  // namespace vantage::perception
