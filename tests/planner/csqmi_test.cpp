#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/planner/csqmi.hpp>

namespace vantage::planner {
namespace {

CsqmiModel model_with(CsqmiOptions options = {}) {
  auto model = CsqmiModel::create(options);
  EXPECT_TRUE(model.has_value()) << model.error().message;
  return *model;
}

std::vector<BeamCell> uniform_beam(const std::vector<double>& occupancy, double spacing) {
  std::vector<BeamCell> cells;
  for (std::size_t i = 0; i < occupancy.size(); ++i) {
    cells.push_back({occupancy[i], static_cast<double>(i + 1) * spacing});
  }
  return cells;
}

mapping::DenseAngleGrid make_grid(int width, int height, int bins, float fill,
                                  double resolution = 0.05) {
  mapping::DenseAngleGrid grid;
  grid.geometry.origin = {0.0, 0.0};
  grid.geometry.resolution = resolution;
  grid.geometry.width = width;
  grid.geometry.height = height;
  grid.bins = bins;
  grid.log_odds.assign(grid.geometry.cell_count() * static_cast<std::size_t>(bins), fill);
  return grid;
}

void set_all_bins(mapping::DenseAngleGrid& grid, grid::CellIndex c, float value) {
  for (int b = 0; b < grid.bins; ++b) {
    grid.log_odds[grid.geometry.linear(c) * static_cast<std::size_t>(grid.bins) +
                  static_cast<std::size_t>(b)] = value;
  }
}

TEST(CsqmiBeamTest, FullyKnownBeamScoresZero) {
  const CsqmiModel model = model_with();
  std::vector<double> o(40, 0.0);
  o[30] = 1.0;
  o[31] = 1.0;
  for (const auto& cells : {uniform_beam(o, 0.05), uniform_beam(std::vector<double>(40, 0.0), 0.05),
                            uniform_beam(std::vector<double>(40, 1.0), 0.05)}) {
    EXPECT_NEAR(model.beam(cells), 0.0, 1e-12);
    EXPECT_NEAR(model.beam_all_pairs(cells), 0.0, 1e-12);
  }
  EXPECT_NEAR(model.beam({}), 0.0, 1e-12);
}

TEST(CsqmiBeamTest, FiftyUnknownCellsGiveOneAndAHalfBits) {
  // The reference figure of the research note: 50 cells of 0.1 m at p = 0.5, sigma = 0.03,
  // no minimum range, "no return" at range 0.
  CsqmiOptions options;
  options.min_range = 0.0;
  const CsqmiModel model = model_with(options);
  const auto cells = uniform_beam(std::vector<double>(50, 0.5), 0.1);
  EXPECT_NEAR(model.beam_all_pairs(cells), 1.50, 0.005);
  EXPECT_NEAR(model.beam(cells), model.beam_all_pairs(cells), 1e-8);
}

TEST(CsqmiBeamTest, UnknownSpaceScoresMoreThanKnownSpace) {
  // 5 m at 0.05 m: free space around the sensor, then a wall at 3 m.
  const CsqmiModel model = model_with();
  std::vector<double> known(100, 0.001);
  for (std::size_t i = 60; i < 100; ++i) known[i] = 0.999;
  std::vector<double> partly = known;
  for (std::size_t i = 30; i < 60; ++i) partly[i] = 0.5;
  std::vector<double> unknown(100, 0.5);
  for (std::size_t i = 0; i < 10; ++i) unknown[i] = 0.001;  // the robot's own surroundings
  const double i_known = model.beam(uniform_beam(known, 0.05));
  const double i_partly = model.beam(uniform_beam(partly, 0.05));
  const double i_unknown = model.beam(uniform_beam(unknown, 0.05));
  EXPECT_LT(i_known, 0.05);
  EXPECT_GT(i_partly, i_known + 0.5);
  EXPECT_GT(i_unknown, i_known + 0.5);
}

TEST(CsqmiBeamTest, UnknownCellsInsideTheMinimumRangeGiveNothing) {
  // A depth camera sees nothing nearer than min_range: an unknown cell there cannot be measured.
  const CsqmiModel model = model_with();
  EXPECT_LT(model.beam(uniform_beam(std::vector<double>(8, 0.5), 0.05)), 1e-12);
  EXPECT_GT(model.beam(uniform_beam({0.001, 0.001, 0.001, 0.001, 0.001, 0.001, 0.001, 0.001, 0.001,
                                     0.001, 0.5, 0.5, 0.5},
                                    0.05)),
            0.5);
}

TEST(CsqmiBeamTest, WindowedLookupEqualsAllPairsSum) {
  const CsqmiModel model = model_with();
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(unit(rng) * 150);
    std::vector<BeamCell> cells;
    double range = unit(rng) * 0.05;
    const int kind = trial % 4;
    for (int i = 0; i < n; ++i) {
      double o = 0.5;
      const double u = unit(rng);
      if (kind == 0) o = u;                                   // anything
      if (kind == 1) o = u < 0.7 ? 0.5 : u;                   // mostly unknown
      if (kind == 2) o = u < 0.9 ? 0.02 * u : 0.9 + 0.1 * u;  // mapped: free, then walls
      if (kind == 3) o = u < 0.5 ? 0.3 + 0.4 * u : 0.1;       // uncertain
      cells.push_back({o, range});
      range += unit(rng) * 0.0707;  // chord-centre spacing of grid cells at 0.05 m
    }
    const double windowed = model.beam(cells);
    const double all_pairs = model.beam_all_pairs(cells);
    worst = std::max(worst, std::abs(windowed - all_pairs));
    ASSERT_NEAR(windowed, all_pairs, 1e-8) << "trial " << trial << " n " << n;
  }
  RecordProperty("worst_abs_difference", std::to_string(worst));
}

TEST(CsqmiBeamTest, NarrowWindowIsDetectablyDifferent) {
  // The comparison above can fail: a one-sigma window is visibly wrong.
  CsqmiOptions options;
  options.window_sigmas = 1.0;
  options.min_range = 0.0;
  const CsqmiModel model = model_with(options);
  const auto cells = uniform_beam(std::vector<double>(60, 0.5), 0.01);
  EXPECT_GT(std::abs(model.beam(cells) - model.beam_all_pairs(cells)), 1e-4);
}

TEST(CsqmiOptionsTest, RejectsInvalidValuesNamingTheOption) {
  CsqmiOptions options;
  options.sigma = -1.0;
  auto model = CsqmiModel::create(options);
  ASSERT_FALSE(model.has_value());
  EXPECT_EQ(model.error().code, PlannerError::kInvalidOptions);
  EXPECT_NE(model.error().message.find("sigma"), std::string::npos);
  options = {};
  options.min_range = 6.0;
  EXPECT_FALSE(CsqmiModel::create(options).has_value());
  options = {};
  options.beams = 0;
  EXPECT_FALSE(CsqmiModel::create(options).has_value());
}

TEST(CsqmiPanoramaTest, KnownMapScoresNearZeroAndUnknownMapScoresHigh) {
  const CsqmiModel model = model_with();
  // 12 m x 12 m: free inside, a certain wall ring at 2 m from the centre, known outside too.
  auto known = make_grid(240, 240, 4, -30.0f);
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 240; ++x) {
      const double r = std::hypot(x - 119.5, y - 119.5) * 0.05;
      if (r > 2.0 && r < 2.15) set_all_bins(known, {x, y}, 30.0f);
    }
  }
  // The same room with the ring and everything beyond 1 m from the centre unknown.
  auto unknown = make_grid(240, 240, 4, 0.0f);
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 240; ++x) {
      if (std::hypot(x - 119.5, y - 119.5) * 0.05 < 1.0) set_all_bins(unknown, {x, y}, -30.0f);
    }
  }
  const Eigen::Vector2d centre(6.0, 6.0);
  const double i_known = model.panorama(known, centre);
  const double i_unknown = model.panorama(unknown, centre);
  EXPECT_LT(i_known, 1e-6);
  EXPECT_GT(i_unknown, 10.0);
}

TEST(CsqmiPanoramaTest, CellsAtTheMapperClampBoundsReadAsCertain) {
  // The angle grid clamps log-odds to [-2, 3.5]: a saturated map is as known as it gets.
  auto grid = make_grid(240, 240, 4, -2.0f);
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 240; ++x) {
      const double r = std::hypot(x - 119.5, y - 119.5) * 0.05;
      if (r > 2.0 && r < 2.15) set_all_bins(grid, {x, y}, 3.5f);
    }
  }
  const Eigen::Vector2d centre(6.0, 6.0);
  EXPECT_NEAR(model_with().panorama(grid, centre), 0.0, 1e-12);
  CsqmiOptions literal;
  literal.free_log_odds = -std::numeric_limits<double>::infinity();
  literal.occupied_log_odds = std::numeric_limits<double>::infinity();
  EXPECT_GT(model_with(literal).panorama(grid, centre), 1.0);  // p = 0.12 per free cell
}

TEST(CsqmiPanoramaTest, IndependenceFilterDropsOverlappingBeams) {
  CsqmiOptions all;
  all.independent_beams_only = false;
  auto unknown = make_grid(240, 240, 4, 0.0f);
  for (int y = 100; y < 140; ++y) {
    for (int x = 100; x < 140; ++x) set_all_bins(unknown, {x, y}, -30.0f);
  }
  const Eigen::Vector2d centre(6.0, 6.0);
  const double filtered = model_with().panorama(unknown, centre);
  const double unfiltered = model_with(all).panorama(unknown, centre);
  EXPECT_LT(filtered, unfiltered);
  // One beam cannot overlap itself.
  CsqmiOptions one;
  one.beams = 1;
  CsqmiOptions one_all = one;
  one_all.independent_beams_only = false;
  EXPECT_DOUBLE_EQ(model_with(one).panorama(unknown, centre),
                   model_with(one_all).panorama(unknown, centre));
}

// The point of the angle grid: a wall mapped from its west side is still unknown seen from the
// east, so a viewpoint east of it scores more than the mirrored one on the west; a plain grid
// (one bin) cannot tell the two apart.
TEST(CsqmiPanoramaTest, WallSeenFromOneSideScoresInformationOnItsUnseenSide) {
  const int size = 400;  // 20 m, free and known all round: beams never leave the map
  const auto build = [&](int bins) {
    auto grid = make_grid(size, size, bins, -8.0f);
    for (int y = 140; y < 260; ++y) {
      for (int x = 199; x <= 200; ++x) {
        for (int b = 0; b < bins; ++b) {
          // Rays travelling east (directions in (-90, 90) degrees) saw the wall.
          const double centre = (b + 0.5) * 2.0 * std::numbers::pi / bins;
          const bool seen = bins == 1 || std::cos(centre) > 0.0;
          grid.log_odds[grid.geometry.linear({x, y}) * static_cast<std::size_t>(bins) +
                        static_cast<std::size_t>(b)] = seen ? 8.0f : 0.0f;
        }
      }
    }
    return grid;
  };
  const CsqmiModel model = model_with();
  const Eigen::Vector2d west(8.025, 10.025), east(11.975, 10.025);  // cell centres, mirrored
  const auto angle = build(4);
  const double i_west = model.panorama(angle, west);
  const double i_east = model.panorama(angle, east);
  EXPECT_GT(i_east, i_west + 5.0);
  EXPECT_LT(i_west, 0.5);
  const auto plain = build(1);
  const double plain_west = model.panorama(plain, west);
  EXPECT_NEAR(plain_west, model.panorama(plain, east), 1e-3 * std::max(plain_west, 1.0));
}

TEST(CsqmiFieldTest, MatchesPanoramaAtCellCentres) {
  // A random angle grid: free, occupied and unknown patches in every bin.
  auto grid = make_grid(120, 90, 4, 0.0f);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (float& v : grid.log_odds) {
    const double u = unit(rng);
    v = u < 0.5 ? -4.0f : (u < 0.6 ? 5.0f : (u < 0.8 ? 0.0f : static_cast<float>(6 * u - 3)));
  }
  const CsqmiModel model = model_with();
  auto field = CsqmiField::create(model, grid);
  ASSERT_TRUE(field.has_value()) << field.error().message;
  const std::vector<grid::CellIndex> cells = {{0, 0},   {119, 89}, {60, 45}, {10, 80},
                                              {100, 3}, {33, 44},  {61, 45}, {60, 46}};
  for (const auto& c : cells) {
    const double expected = model.panorama(grid, grid.geometry.center(c));
    EXPECT_NEAR(field->at(c), expected, 1e-9 * std::max(1.0, expected)) << c.x << "," << c.y;
  }
  // Repeated evaluation gives the same value (the bookkeeping is reset).
  EXPECT_DOUBLE_EQ(field->at({60, 45}), field->at({60, 45}));
  EXPECT_EQ(field->evaluations(), cells.size() + 2);
}

TEST(CsqmiFieldTest, RegionLimitsTheEvaluatedCells) {
  const auto grid = make_grid(100, 100, 4, 0.0f);
  const CsqmiModel model = model_with();
  auto field = CsqmiField::create(model, grid, {20, 20}, {30, 40});
  ASSERT_TRUE(field.has_value());
  EXPECT_TRUE(field->in_region({25, 35}));
  EXPECT_FALSE(field->in_region({31, 35}));
  EXPECT_NEAR(field->at({25, 35}), model.panorama(grid, grid.geometry.center({25, 35})), 1e-9);
  EXPECT_FALSE(CsqmiField::create(model, grid, {200, 200}, {300, 300}).has_value());
}

TEST(CsqmiFieldTest, RejectsInconsistentGrid) {
  auto grid = make_grid(10, 10, 4, 0.0f);
  grid.log_odds.resize(50);
  auto field = CsqmiField::create(model_with(), grid);
  ASSERT_FALSE(field.has_value());
  EXPECT_EQ(field.error().code, PlannerError::kInvalidInput);
}

}  // namespace
}  // namespace vantage::planner
