#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

#include <vantage/grid/map_io.hpp>
#include <vantage/planner/partition.hpp>
#include <vantage/planner/skeleton.hpp>

namespace vantage::planner {
namespace {

using grid::CellIndex;
using grid::OccupancyGrid;

OccupancyGrid blank_map(int width, int height, std::int8_t fill, double resolution = 0.05) {
  grid::GridGeometry g;
  g.resolution = resolution;
  g.width = width;
  g.height = height;
  return OccupancyGrid(g, fill);
}

void fill_rect(OccupancyGrid& map, int x0, int y0, int x1, int y1, std::int8_t value) {
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) map.at({x, y}) = value;
  }
}

int neighbours(const Skeleton& s, CellIndex c) {
  int n = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if ((dx != 0 || dy != 0) && s.on_skeleton({c.x + dx, c.y + dy})) ++n;
    }
  }
  return n;
}

int count_ends(const Skeleton& s) {
  int ends = 0;
  for (const CellIndex& c : s.cells) ends += neighbours(s, c) == 1 ? 1 : 0;
  return ends;
}

Skeleton build(const OccupancyGrid& map, Eigen::Vector2d robot, SkeletonOptions options = {}) {
  auto builder = SkeletonBuilder::create(options);
  EXPECT_TRUE(builder.has_value());
  return builder->build(map, robot);
}

std::vector<std::uint8_t> opencv_thinning(const std::vector<std::uint8_t>& image, int w, int h) {
  cv::Mat src(h, w, CV_8UC1);
  for (int i = 0; i < w * h; ++i) src.data[i] = image[static_cast<std::size_t>(i)] ? 255 : 0;
  cv::Mat dst;
  cv::ximgproc::thinning(src, dst, cv::ximgproc::THINNING_ZHANGSUEN);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h);
  for (int i = 0; i < w * h; ++i) out[static_cast<std::size_t>(i)] = dst.data[i] ? 1 : 0;
  return out;
}

TEST(ThinningTest, EqualsOpenCvZhangSuenOnRandomShapes) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> coord(2, 117), size(3, 40);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 120, h = 100;
    cv::Mat shape(h, w, CV_8UC1, cv::Scalar(0));
    for (int k = 0; k < 6; ++k) {
      const int x = coord(rng), y = coord(rng) % 97 + 1;
      if (k % 2 == 0) {
        cv::rectangle(shape, cv::Rect(x, y, size(rng), size(rng)), cv::Scalar(255), cv::FILLED);
      } else {
        cv::circle(shape, cv::Point(x, y), size(rng) / 2, cv::Scalar(255), cv::FILLED);
      }
    }
    cv::rectangle(shape, cv::Rect(0, 0, w, h), cv::Scalar(0), 1);  // zero border
    std::vector<std::uint8_t> image(shape.data, shape.data + w * h);
    const auto expected = opencv_thinning(image, w, h);
    thin_zhang_suen(image, w, h);
    ASSERT_EQ(image, expected) << "trial " << trial;
  }
}

TEST(ThinningTest, EqualsOpenCvZhangSuenOnTheIntelLabFreeSpace) {
  auto map = grid::load_map(VANTAGE_SOURCE_DIR "/config/worlds/intel_lab/map.yaml");
  ASSERT_TRUE(map.has_value()) << map.error().message;
  const auto& g = map->grid.geometry;
  const int w = g.width + 2, h = g.height + 2;
  std::vector<std::uint8_t> image(static_cast<std::size_t>(w) * h, 0);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const auto v = map->grid.at({x, y});
      image[static_cast<std::size_t>(y + 1) * w + static_cast<std::size_t>(x + 1)] =
          (v >= 0 && v <= 10) ? 1 : 0;
    }
  }
  const auto expected = opencv_thinning(image, w, h);
  thin_zhang_suen(image, w, h);
  EXPECT_EQ(image, expected);
}

TEST(SkeletonTest, CorridorGivesItsCentreLine) {
  auto map = blank_map(100, 40, grid::kOccupied);
  fill_rect(map, 10, 12, 89, 27, grid::kFree);  // 4 m x 0.8 m, centre line between rows 19/20
  const Skeleton s = build(map, {2.5, 1.0});
  ASSERT_TRUE(s.start.has_value());
  ASSERT_FALSE(s.cells.empty());
  int min_x = 1000, max_x = -1;
  for (const CellIndex& c : s.cells) {
    EXPECT_GE(c.y, 19);
    EXPECT_LE(c.y, 20);
    min_x = std::min(min_x, c.x);
    max_x = std::max(max_x, c.x);
  }
  EXPECT_LE(min_x, 20);  // reaches near both ends (less the clearance)
  EXPECT_GE(max_x, 79);
  EXPECT_EQ(count_ends(s), 2);
  for (const CellIndex& c : s.cells) EXPECT_LE(neighbours(s, c), 2) << c.x << "," << c.y;
}

TEST(SkeletonTest, ShortSpursArePrunedAndLongBranchesKept) {
  // A 1 m wide corridor with a shallow 0.6 m wide alcove (a spur) and a long side corridor.
  auto map = blank_map(160, 80, grid::kOccupied);
  fill_rect(map, 10, 30, 149, 49, grid::kFree);
  fill_rect(map, 40, 50, 51, 57, grid::kFree);    // alcove: 0.6 m wide, 0.4 m deep
  fill_rect(map, 100, 50, 119, 77, grid::kFree);  // side corridor: 1 m wide, 1.4 m long
  SkeletonOptions no_pruning;
  no_pruning.clearance = 0.1;
  no_pruning.min_branch_length = 0.0;
  SkeletonOptions pruning = no_pruning;
  pruning.min_branch_length = 0.5;
  const Eigen::Vector2d robot(1.0, 2.0);
  const Skeleton raw = build(map, robot, no_pruning);
  const Skeleton pruned = build(map, robot, pruning);
  EXPECT_GE(count_ends(raw), 4);  // both corridor ends, the side corridor and the alcove
  EXPECT_EQ(count_ends(pruned), 3);
  // The side corridor's branch survives.
  bool side_branch = false;
  for (const CellIndex& c : pruned.cells) side_branch = side_branch || c.y > 65;
  EXPECT_TRUE(side_branch);
  for (const CellIndex& c : pruned.cells) {
    if (c.x >= 38 && c.x <= 53) {
      EXPECT_LE(c.y, 44) << "alcove spur left at " << c.x << "," << c.y;
    }
  }
}

TEST(SkeletonTest, KeepsOnlyTheRegionOfTheRobot) {
  auto map = blank_map(120, 40, grid::kOccupied);
  fill_rect(map, 5, 5, 50, 34, grid::kFree);
  fill_rect(map, 60, 5, 114, 34, grid::kFree);
  const Skeleton s = build(map, {1.0, 1.0});
  ASSERT_TRUE(s.start.has_value());
  ASSERT_FALSE(s.cells.empty());
  for (const CellIndex& c : s.cells) EXPECT_LE(c.x, 50);
  EXPECT_TRUE(s.in_region({30, 20}));
  EXPECT_FALSE(s.in_region({90, 20}));
}

TEST(SkeletonTest, UnknownSpaceIsNotFree) {
  auto map = blank_map(100, 40, grid::kUnknown);
  fill_rect(map, 10, 12, 89, 27, grid::kFree);
  const Skeleton s = build(map, {2.5, 1.0});
  ASSERT_FALSE(s.cells.empty());
  for (const CellIndex& c : s.cells) {
    EXPECT_GE(c.y, 19);
    EXPECT_LE(c.y, 20);
  }
}

TEST(SkeletonTest, RobotNearAWallAttachesToTheClearedRegion) {
  auto map = blank_map(100, 40, grid::kOccupied);
  fill_rect(map, 10, 12, 89, 27, grid::kFree);
  const Skeleton s = build(map, {2.5, 0.62});  // row 12: free, but within the clearance
  ASSERT_TRUE(s.start.has_value());
  EXPECT_TRUE(s.in_region(*s.start));
  EXPECT_FALSE(s.cells.empty());
  // On the wall's surface (SLAM drift): attached through the free cells beside it.
  EXPECT_TRUE(build(map, {2.5, 0.57}).start.has_value());
  SkeletonOptions strict;
  strict.max_attach_distance = 0.1;
  EXPECT_FALSE(build(map, {2.5, 0.57}, strict).start.has_value());
  // Deep inside the wall, or off the map: not in free space.
  EXPECT_FALSE(build(map, {2.5, 0.1}).start.has_value());
  EXPECT_TRUE(build(map, {-5.0, -5.0}).cells.empty());
}

TEST(SkeletonTest, RejectsInvalidOptions) {
  SkeletonOptions options;
  options.free_threshold = 150;
  auto builder = SkeletonBuilder::create(options);
  ASSERT_FALSE(builder.has_value());
  EXPECT_NE(builder.error().message.find("free_threshold"), std::string::npos);
}

TEST(PruneSpursTest, LeavesAFreeStandingPathWhole) {
  const int w = 30, h = 10;
  std::vector<std::uint8_t> mask(w * h, 0);
  for (int x = 3; x < 8; ++x) mask[5 * w + x] = 1;  // 0.25 m long, shorter than the limit
  const auto before = mask;
  prune_spurs(mask, w, h, 0.05, 0.5);
  EXPECT_EQ(mask, before);
}

Skeleton line_skeleton(int length) {
  Skeleton s;
  s.geometry.resolution = 0.05;
  s.geometry.width = length + 10;
  s.geometry.height = 10;
  s.mask.assign(s.geometry.cell_count(), 0);
  for (int x = 5; x < 5 + length; ++x) {
    s.mask[s.geometry.linear({x, 5})] = 1;
    s.cells.push_back({x, 5});
  }
  return s;
}

TEST(PartitionTest, CaptureCutsTheSkeletonIntoSegments) {
  const Skeleton s = line_skeleton(100);  // x = 5..104 on row 5
  const PartitionOptions options;
  const auto whole = partition_skeleton(s, {}, options);
  ASSERT_EQ(whole.segments.size(), 1u);
  EXPECT_EQ(whole.segments[0].cells.size(), 100u);

  const std::vector<Eigen::Vector2d> one = {s.geometry.center({40, 5}) + Eigen::Vector2d(0, 0.3)};
  const auto two = partition_skeleton(s, one, options);
  ASSERT_EQ(two.segments.size(), 2u);
  ASSERT_EQ(two.cuts.size(), 1u);
  EXPECT_EQ(two.cuts[0], (CellIndex{40, 5}));
  for (const auto& seg : two.segments) {
    for (const CellIndex& c : seg.cells) EXPECT_GT(std::abs(c.x - 40), 1);
  }

  const std::vector<Eigen::Vector2d> both = {s.geometry.center({40, 5}),
                                             s.geometry.center({80, 5})};
  EXPECT_EQ(partition_skeleton(s, both, options).segments.size(), 3u);

  const std::vector<Eigen::Vector2d> far = {s.geometry.center({40, 5}) + Eigen::Vector2d(0, 2.0)};
  const auto untouched = partition_skeleton(s, far, options);
  EXPECT_EQ(untouched.segments.size(), 1u);
  EXPECT_TRUE(untouched.cuts.empty());
}

TEST(PartitionTest, SegmentsAreOrderedFromAnEnd) {
  const Skeleton s = line_skeleton(50);
  const auto p = partition_skeleton(s, {}, PartitionOptions{});
  ASSERT_EQ(p.segments.size(), 1u);
  const auto& seg = p.segments[0];
  EXPECT_TRUE(seg.cells.front() == (CellIndex{5, 5}) || seg.cells.front() == (CellIndex{54, 5}));
  for (std::size_t i = 0; i < seg.cells.size(); ++i) {
    EXPECT_EQ(seg.hops[i], std::abs(seg.cells[i].x - seg.cells.front().x));
  }
}

}  // namespace
}  // namespace vantage::planner
