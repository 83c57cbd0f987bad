#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/base/yaml_reader.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/slam/slam_filter.hpp>

#include "synthetic_world.hpp"

namespace vantage::slam {
namespace {

using testing::LaserSpec;
using testing::office_tour;
using testing::office_world;
using testing::simulate_scan;

struct Recording {
  std::vector<Pose2> truth;
  std::vector<Pose2> odometry;
  std::vector<PlanarScan> scans;
};

// The office tour with odometry that drifts (a yaw bias of 0.01 rad per metre and noise) and
// scans with 1 cm range noise; the odometry frame starts at the true pose.
Recording record_tour(std::uint64_t seed, std::size_t max_steps = 100000) {
  Recording r;
  const auto world = office_world();
  const std::vector<Pose2> tour = office_tour(0.1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  LaserSpec laser;
  laser.noise = 0.01;
  Pose2 odom = tour.front();
  for (std::size_t k = 0; k < tour.size() && k < max_steps; ++k) {
    if (k > 0) {
      const Pose2 step = relative(tour[k - 1], tour[k]);
      const double d = std::hypot(step.x, step.y);
      const Pose2 noisy{step.x * (1.0 + 0.02 * normal(rng)), step.y + 0.01 * d * normal(rng),
                        step.yaw + 0.01 * d + 0.02 * std::abs(step.yaw) * normal(rng)};
      odom = odom * noisy;
    }
    r.truth.push_back(tour[k]);
    r.odometry.push_back(odom);
    r.scans.push_back(simulate_scan(world, tour[k], laser, &rng, Time::from_seconds(0.25 * k)));
  }
  return r;
}

SlamOptions fast_options() {
  SlamOptions o;
  o.particles = 10;
  o.xmin = -10.0;
  o.ymin = -10.0;
  o.xmax = 15.0;
  o.ymax = 10.0;
  o.seed = 11;
  return o;
}

double position_error(const Pose2& a, const Pose2& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

TEST(SlamFilterTest, CorrectsDriftingOdometryOnATour) {
  const Recording rec = record_tour(1);
  auto filter = SlamFilter::create(fast_options());
  ASSERT_TRUE(filter) << filter.error().message;
  Pose2 last;
  for (std::size_t k = 0; k < rec.scans.size(); ++k) {
    auto step = filter->process(rec.odometry[k], rec.scans[k]);
    ASSERT_TRUE(step) << step.error().message;
    last = step->pose;
  }
  const std::vector<TrajectoryPoint> traj = filter->trajectory();
  ASSERT_EQ(traj.size(), filter->processed_scans());
  double sum = 0.0, worst = 0.0;
  for (const TrajectoryPoint& p : traj) {
    const double e = position_error(p.pose, rec.truth[p.input_index]);
    sum += e;
    worst = std::max(worst, e);
  }
  const double odometry_end_error = position_error(rec.odometry.back(), rec.truth.back());
  EXPECT_GT(odometry_end_error, 0.3) << "the odometry must drift for this test to mean anything";
  EXPECT_LT(sum / static_cast<double>(traj.size()), 0.05);
  EXPECT_LT(worst, 0.15);
  EXPECT_LT(position_error(filter->best_pose(), rec.truth[traj.back().input_index]), 0.1);
  EXPECT_LT(position_error(last, rec.truth.back()), 0.1) << "dead reckoning after the last scan";
}

TEST(SlamFilterTest, SameSeedGivesTheSameResult) {
  const Recording rec = record_tour(2, 150);
  std::vector<Pose2> ends;
  for (std::uint64_t seed : {5u, 5u, 6u}) {
    SlamOptions o = fast_options();
    o.seed = seed;
    auto filter = SlamFilter::create(o);
    for (std::size_t k = 0; k < rec.scans.size(); ++k) {
      ASSERT_TRUE(filter->process(rec.odometry[k], rec.scans[k]));
    }
    ends.push_back(filter->particle(3).pose);
  }
  EXPECT_EQ(ends[0].x, ends[1].x);
  EXPECT_EQ(ends[0].y, ends[1].y);
  EXPECT_EQ(ends[0].yaw, ends[1].yaw);
  EXPECT_NE(ends[0].x, ends[2].x) << "another seed draws other particles";
}

TEST(SlamFilterTest, ProcessesScansOnlyAfterTheUpdateGates) {
  const auto world = office_world();
  const auto scan_at = [&](const Pose2& p, double t) {
    return simulate_scan(world, p, LaserSpec{}, nullptr, Time::from_seconds(t));
  };
  {  // linear: 0.3 m steps, linearUpdate 1 m
    auto filter = SlamFilter::create(fast_options());
    std::vector<std::size_t> processed;
    for (int k = 0; k < 9; ++k) {
      const Pose2 p{0.3 * k, -1.5, 0.0};
      if (filter->process(p, scan_at(p, k))->processed)
        processed.push_back(static_cast<std::size_t>(k));
    }
    EXPECT_EQ(processed, (std::vector<std::size_t>{0, 4, 8}));
  }
  {  // angular: 0.2 rad steps, angularUpdate 0.5 rad
    auto filter = SlamFilter::create(fast_options());
    std::vector<std::size_t> processed;
    for (int k = 0; k < 7; ++k) {
      const Pose2 p{1.0, 0.0, 0.2 * k};
      if (filter->process(p, scan_at(p, k))->processed)
        processed.push_back(static_cast<std::size_t>(k));
    }
    EXPECT_EQ(processed, (std::vector<std::size_t>{0, 3, 6}));
  }
  {  // temporal: standing still, temporalUpdate 2 s, one scan per second
    SlamOptions o = fast_options();
    o.temporal_update = 2.0;
    auto filter = SlamFilter::create(o);
    std::vector<std::size_t> processed;
    for (int k = 0; k < 7; ++k) {
      const Pose2 p{1.0, 0.0, 0.0};
      if (filter->process(p, scan_at(p, k))->processed)
        processed.push_back(static_cast<std::size_t>(k));
    }
    EXPECT_EQ(processed, (std::vector<std::size_t>{0, 3, 6}));
  }
}

TEST(SlamFilterTest, ResamplesExactlyWhenNeffDropsBelowTheThreshold) {
  const Recording rec = record_tour(3, 250);
  for (double threshold : {0.0, 0.5, 0.9}) {
    SlamOptions o = fast_options();
    o.resample_threshold = threshold;
    auto filter = SlamFilter::create(o);
    bool first = true;
    for (std::size_t k = 0; k < rec.scans.size(); ++k) {
      auto step = filter->process(rec.odometry[k], rec.scans[k]);
      ASSERT_TRUE(step);
      if (!step->processed) continue;
      if (first) {  // the first scan only starts the map
        first = false;
        continue;
      }
      EXPECT_EQ(step->resampled, step->neff < threshold * o.particles)
          << "threshold " << threshold << " neff " << step->neff;
    }
    if (threshold == 0.0) {
      EXPECT_EQ(filter->resamplings(), 0u);
    }
    if (threshold == 0.9) {
      EXPECT_GT(filter->resamplings(), 0u);
    }
  }
}

TEST(SlamFilterTest, MapToOdomMapsOdometryOntoTheEstimate) {
  const Recording rec = record_tour(5, 120);
  auto filter = SlamFilter::create(fast_options());
  for (std::size_t k = 0; k < rec.scans.size(); ++k) {
    auto step = filter->process(rec.odometry[k], rec.scans[k]);
    ASSERT_TRUE(step);
    const Pose2 via = step->map_to_odom * rec.odometry[k];
    EXPECT_NEAR(via.x, step->pose.x, 1e-9);
    EXPECT_NEAR(via.y, step->pose.y, 1e-9);
    EXPECT_NEAR(angle_diff(via.yaw, step->pose.yaw), 0.0, 1e-9);
  }
}

TEST(SlamFilterTest, SavedMapRoundTripsInMapServerFormat) {
  const Recording rec = record_tour(6, 200);
  auto filter = SlamFilter::create(fast_options());
  for (std::size_t k = 0; k < rec.scans.size(); ++k) {
    ASSERT_TRUE(filter->process(rec.odometry[k], rec.scans[k]));
  }
  const grid::OccupancyGrid map = filter->occupancy_grid();
  ASSERT_GT(map.geometry.width, 50);
  const auto dir = std::filesystem::temp_directory_path() / "vantage_slam_map_roundtrip";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(grid::save_map(map, dir / "office"));
  auto loaded = grid::load_map(dir / "office.yaml");
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->grid.geometry.width, map.geometry.width);
  EXPECT_EQ(loaded->grid.geometry.height, map.geometry.height);
  EXPECT_NEAR(loaded->grid.geometry.origin.x(), map.geometry.origin.x(), 1e-9);
  EXPECT_NEAR(loaded->grid.geometry.origin.y(), map.geometry.origin.y(), 1e-9);
  EXPECT_EQ(loaded->grid.cells, map.cells);
  std::filesystem::remove_all(dir);
}

TEST(LocalizationTest, LocalizesOnASavedMapWithoutChangingIt) {
  const auto world = office_world();
  const auto dir = std::filesystem::temp_directory_path() / "vantage_slam_localization";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(grid::save_map(testing::rasterize(world, 0.05), dir / "office"));
  auto loaded = grid::load_map(dir / "office.yaml");
  ASSERT_TRUE(loaded) << loaded.error().message;
  std::filesystem::remove_all(dir);

  const Recording rec = record_tour(7, 200);
  SlamOptions o = fast_options();
  o.particles = 20;
  o.linear_update = 0.3;
  const Pose2 guess = rec.truth.front() * Pose2{0.15, -0.1, 0.06};
  auto filter = SlamFilter::create_localization(o, loaded->grid, guess);
  ASSERT_TRUE(filter) << filter.error().message;
  EXPECT_TRUE(filter->localization_only());
  const grid::OccupancyGrid before = filter->occupancy_grid();
  // The odometry frame is unrelated to the map frame here: shift it.
  const Pose2 odom_in_map{3.0, -2.0, 0.7};
  std::size_t processed = 0;
  double worst_late = 0.0;
  for (std::size_t k = 0; k < rec.scans.size(); ++k) {
    auto step = filter->process(odom_in_map.inverse() * rec.odometry[k], rec.scans[k]);
    ASSERT_TRUE(step);
    if (!step->processed) continue;
    if (++processed > 3)
      worst_late = std::max(worst_late, position_error(step->pose, rec.truth[k]));
  }
  EXPECT_GT(processed, 10u);
  EXPECT_LT(worst_late, 0.06);
  EXPECT_EQ(filter->occupancy_grid(), before) << "localization never writes the map";
}

TEST(SlamFilterTest, RejectsUnusableScansAndMaps) {
  auto filter = SlamFilter::create(fast_options());
  PlanarScan empty;
  empty.range_max = 10.0;
  auto step = filter->process({}, empty);
  ASSERT_FALSE(step);
  EXPECT_EQ(step.error().code, SlamError::kInvalidScan);
  auto none = SlamFilter::create_localization(fast_options(), grid::OccupancyGrid{}, {});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, SlamError::kInvalidMap);
}

TEST(SlamOptionsTest, DefaultsAreGmappingsAndValid) {
  const SlamOptions o;
  EXPECT_TRUE(o.validate());
  EXPECT_EQ(o.particles, 30);
  EXPECT_DOUBLE_EQ(o.delta, 0.05);
  EXPECT_DOUBLE_EQ(o.linear_update, 1.0);
  EXPECT_DOUBLE_EQ(o.angular_update, 0.5);
  EXPECT_DOUBLE_EQ(o.resample_threshold, 0.5);
  EXPECT_DOUBLE_EQ(o.lsigma, 0.075);
  EXPECT_DOUBLE_EQ(o.ogain, 3.0);
  EXPECT_DOUBLE_EQ(o.srt, 0.2);
  EXPECT_DOUBLE_EQ(o.occ_thresh, 0.25);
}

TEST(SlamOptionsTest, InvalidValuesNameTheOption) {
  const auto expect_invalid = [](SlamOptions o, const std::string& name) {
    auto v = o.validate();
    ASSERT_FALSE(v) << name;
    EXPECT_EQ(v.error().code, SlamError::kInvalidOptions);
    EXPECT_NE(v.error().message.find("'" + name + "'"), std::string::npos) << v.error().message;
  };
  SlamOptions o;
  o.particles = 0;
  expect_invalid(o, "particles");
  o = {};
  o.resample_threshold = 1.5;
  expect_invalid(o, "resampleThreshold");
  o = {};
  o.delta = -0.05;
  expect_invalid(o, "delta");
  o = {};
  o.max_range = 10.0;
  o.max_urange = 20.0;
  expect_invalid(o, "maxUrange");
  o = {};
  o.xmin = 5.0;
  o.xmax = 5.0;
  expect_invalid(o, "xmin");
  o = {};
  o.llsamplerange = 10.0;
  o.llsamplestep = 0.001;
  EXPECT_FALSE(o.validate()) << "millions of proposal samples";
  EXPECT_FALSE(SlamFilter::create(o));
}

TEST(SlamOptionsTest, ReadsGmappingParameterNamesFromYaml) {
  auto doc = parse_yaml(
      "particles: 40\nlinearUpdate: 0.5\nangularUpdate: 0.25\nmaxUrange: 12.0\nmaxRange: 15.0\n"
      "srr: 0.05\nproposal: scan_match\nseed: 9\n",
      "slam.yaml");
  ASSERT_TRUE(doc);
  auto map = YamlMap::from(*doc, "slam.yaml");
  ASSERT_TRUE(map);
  auto o = slam_options_from_yaml(*map);
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->particles, 40);
  EXPECT_DOUBLE_EQ(o->linear_update, 0.5);
  EXPECT_DOUBLE_EQ(o->angular_update, 0.25);
  EXPECT_DOUBLE_EQ(*o->max_urange, 12.0);
  EXPECT_DOUBLE_EQ(o->srr, 0.05);
  EXPECT_EQ(o->proposal, Proposal::kScanMatch);
  EXPECT_EQ(o->seed, 9u);
  EXPECT_DOUBLE_EQ(o->lsigma, 0.075) << "absent keys keep the default";
}

TEST(SlamOptionsTest, YamlRejectsUnknownKeysAndBadValues) {
  const auto read = [](const std::string& text) {
    auto doc = parse_yaml(text, "slam.yaml");
    auto map = YamlMap::from(*doc, "slam.yaml");
    return slam_options_from_yaml(*map);
  };
  auto typo = read("particles: 30\nlinearUpdte: 1.0\n");
  ASSERT_FALSE(typo);
  EXPECT_EQ(typo.error().code, ConfigError::kUnknownKey);
  EXPECT_NE(typo.error().message.find("linearUpdte"), std::string::npos);
  EXPECT_NE(typo.error().message.find("slam.yaml:2"), std::string::npos) << typo.error().message;
  auto type = read("particles: many\n");
  ASSERT_FALSE(type);
  EXPECT_EQ(type.error().code, ConfigError::kWrongType);
  auto range = read("particles: -3\n");
  ASSERT_FALSE(range);
  EXPECT_NE(range.error().message.find("particles"), std::string::npos);
  EXPECT_FALSE(read("proposal: best\n"));
}

}  // namespace
}  // namespace vantage::slam
