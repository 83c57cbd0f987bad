#include <algorithm>
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include <vantage/sim/simulation.hpp>

#include "test_worlds.hpp"

namespace vantage::sim {
namespace {

World office() {
  const SimObject chair = testing::box("chair", "chair", {4.0, 2.0, 0.5}, 0.5, 0.5, 0.9);
  const SimObject desk = testing::box("desk", "", {2.0, 4.0, 0.0}, 1.6, 0.8, 0.75);
  return testing::make_world(testing::room(8, 6), {chair, desk}, Pose2{1.0, 1.0, 0.6});
}

Simulation make_sim(World world, std::uint64_t seed = 1) {
  SimulationOptions o;
  o.seed = seed;
  auto sim = Simulation::create(std::move(world), o);
  EXPECT_TRUE(sim) << (sim ? "" : sim.error().message);
  return std::move(*sim);
}

// Drives a fixed pattern for `seconds`: a new command every 100 ms, advancing in chunks of
// `chunk_ns` nanoseconds (cut at the command times, so every run sees the same commands).
StepOutput run(Simulation& sim, double seconds, std::int64_t chunk_ns, SensorDemand demand = {}) {
  StepOutput all;
  const std::int64_t end = Time::from_seconds(seconds).nanoseconds();
  constexpr std::int64_t kCommandPeriod = 100'000'000;
  std::int64_t t = 0, next_command = 0;
  while (true) {
    StepOutput out = sim.advance_to(Time(t), demand);
    for (auto& o : out.odometry) all.odometry.push_back(o);
    for (auto& s : out.scans) all.scans.push_back(std::move(s));
    for (auto& f : out.frames) all.frames.push_back(std::move(f));
    if (t == next_command) {  // a command arriving at sim time t
      sim.command({0.3, 0.4 * std::sin(1e-9 * static_cast<double>(t))});
      next_command += kCommandPeriod;
    }
    if (t == end) break;
    t = std::min({t + chunk_ns, next_command, end});
  }
  return all;
}

bool same_image(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  cv::Mat diff;
  cv::compare(a.reshape(1), b.reshape(1), diff, cv::CMP_NE);
  return cv::countNonZero(diff) == 0;
}

TEST(SimulationTest, SamplesComeAtTheirRates) {
  Simulation sim = make_sim(office());
  const StepOutput out = sim.advance_to(Time::from_seconds(1.0));
  ASSERT_EQ(out.odometry.size(), 51u);  // t = 0, 0.02, ..., 1.0
  ASSERT_EQ(out.scans.size(), 41u);     // t = 0, 0.025, ..., 1.0
  ASSERT_EQ(out.frames.size(), 31u);    // t = 0, 1/30, ..., 1.0
  EXPECT_EQ(out.odometry[7].stamp, Time::from_seconds(0.14));
  EXPECT_EQ(out.scans[3].scan.stamp, Time::from_seconds(0.075));
  EXPECT_EQ(out.frames[1].stamp, Time(33'333'333));
  const StepOutput next = sim.advance_to(Time::from_seconds(1.5));
  EXPECT_EQ(next.odometry.size(), 25u);  // (1.0, 1.5]
  EXPECT_EQ(next.scans.size(), 20u);
  EXPECT_EQ(next.frames.size(), 15u);
  EXPECT_EQ(next.odometry.front().stamp, Time::from_seconds(1.02));
}

TEST(SimulationTest, SameSeedGivesIdenticalSamples) {
  Simulation a = make_sim(office(), 5), b = make_sim(office(), 5);
  const StepOutput ra = run(a, 1.0, 50'000'000), rb = run(b, 1.0, 50'000'000);
  ASSERT_EQ(ra.scans.size(), rb.scans.size());
  for (std::size_t i = 0; i < ra.scans.size(); ++i) {
    ASSERT_EQ(ra.scans[i].scan.ranges, rb.scans[i].scan.ranges) << i;
  }
  ASSERT_EQ(ra.frames.size(), rb.frames.size());
  for (std::size_t i = 0; i < ra.frames.size(); ++i) {
    ASSERT_TRUE(same_image(ra.frames[i].image.rgb, rb.frames[i].image.rgb)) << i;
    ASSERT_TRUE(same_image(ra.frames[i].image.depth, rb.frames[i].image.depth)) << i;
  }
  EXPECT_EQ(ra.odometry.back().pose.x, rb.odometry.back().pose.x);
}

TEST(SimulationTest, DifferentSeedsGiveDifferentNoise) {
  Simulation a = make_sim(office(), 5), b = make_sim(office(), 6);
  const StepOutput ra = run(a, 0.2, 50'000'000), rb = run(b, 0.2, 50'000'000);
  EXPECT_NE(ra.scans[2].scan.ranges, rb.scans[2].scan.ranges);
  EXPECT_FALSE(same_image(ra.frames[2].image.depth, rb.frames[2].image.depth));
  EXPECT_FALSE(same_image(ra.frames[2].image.rgb, rb.frames[2].image.rgb));
  // Same world and commands: the true motion is the same, only the noise differs.
  EXPECT_DOUBLE_EQ(ra.scans[2].ground_truth.x, rb.scans[2].ground_truth.x);
  // Consecutive frames of one run differ in noise too.
  EXPECT_FALSE(same_image(ra.frames[0].image.depth, ra.frames[1].image.depth));
}

TEST(SimulationTest, ChunkingDoesNotChangeTheSamples) {
  Simulation a = make_sim(office(), 9), b = make_sim(office(), 9);
  const StepOutput ra = run(a, 2.0, 100'000'000, {.camera = false});
  const StepOutput rb = run(b, 2.0, 7'000'001, {.camera = false});  // off every sample grid
  ASSERT_EQ(ra.scans.size(), rb.scans.size());
  ASSERT_EQ(ra.odometry.size(), rb.odometry.size());
  for (std::size_t i = 0; i < ra.odometry.size(); ++i) {
    ASSERT_EQ(ra.odometry[i].stamp, rb.odometry[i].stamp);
    ASSERT_EQ(ra.odometry[i].pose.x, rb.odometry[i].pose.x) << i;
    ASSERT_EQ(ra.odometry[i].ground_truth.yaw, rb.odometry[i].ground_truth.yaw) << i;
  }
  for (std::size_t i = 0; i < ra.scans.size(); ++i) {
    ASSERT_EQ(ra.scans[i].scan.ranges, rb.scans[i].scan.ranges) << i;
  }
}

TEST(SimulationTest, SkippingTheCameraLeavesOtherSensorsAlone) {
  Simulation a = make_sim(office(), 3), b = make_sim(office(), 3);
  const StepOutput with = run(a, 0.5, 100'000'000);
  const StepOutput without = run(b, 0.5, 100'000'000, {.camera = false});
  EXPECT_FALSE(with.frames.empty());
  EXPECT_TRUE(without.frames.empty());
  ASSERT_EQ(with.scans.size(), without.scans.size());
  for (std::size_t i = 0; i < with.scans.size(); ++i) {
    ASSERT_EQ(with.scans[i].scan.ranges, without.scans[i].scan.ranges);
  }
  // A later frame is the same whether or not the earlier ones were rendered.
  StepOutput later_a = a.advance_to(Time::from_seconds(0.6));
  StepOutput later_b = b.advance_to(Time::from_seconds(0.6));
  ASSERT_EQ(later_a.frames.size(), later_b.frames.size());
  ASSERT_FALSE(later_a.frames.empty());
  EXPECT_TRUE(same_image(later_a.frames.back().image.depth, later_b.frames.back().image.depth));
}

TEST(SimulationTest, GroundTruthOnlyFramesMatchTheRenderedOnes) {
  Simulation a = make_sim(office(), 4), b = make_sim(office(), 4);
  const StepOutput full = run(a, 1.0, 100'000'000);
  const StepOutput truth = run(b, 1.0, 100'000'000, {.camera_images = false});
  ASSERT_EQ(full.frames.size(), truth.frames.size());
  ASSERT_FALSE(full.frames.empty());
  bool any_object = false;
  for (std::size_t i = 0; i < full.frames.size(); ++i) {
    const CameraFrame& f = full.frames[i];
    const CameraFrame& t = truth.frames[i];
    EXPECT_EQ(f.stamp, t.stamp);
    EXPECT_EQ(f.ground_truth.yaw, t.ground_truth.yaw);
    EXPECT_TRUE(t.image.rgb.empty());
    ASSERT_EQ(f.image.objects.size(), t.image.objects.size()) << i;
    for (std::size_t j = 0; j < f.image.objects.size(); ++j) {
      any_object = true;
      EXPECT_EQ(f.image.objects[j].bbox, t.image.objects[j].bbox);
      EXPECT_EQ(f.image.objects[j].pixel_area, t.image.objects[j].pixel_area);
    }
  }
  EXPECT_TRUE(any_object);
  // The frames after are the same whether or not the earlier ones were shaded.
  StepOutput later_a = a.advance_to(Time::from_seconds(1.1));
  StepOutput later_b = b.advance_to(Time::from_seconds(1.1));
  ASSERT_EQ(later_a.frames.size(), later_b.frames.size());
  ASSERT_FALSE(later_a.frames.empty());
  EXPECT_TRUE(same_image(later_a.frames.back().image.rgb, later_b.frames.back().image.rgb));
}

TEST(SimulationTest, StartsFromASeededPoseWhenTheWorldNamesNone) {
  auto world = [] { return testing::make_world(testing::room(8, 6)); };
  Simulation a = make_sim(world(), 21), b = make_sim(world(), 21), c = make_sim(world(), 22);
  EXPECT_EQ(a.start_pose().x, b.start_pose().x);
  EXPECT_EQ(a.start_pose().yaw, b.start_pose().yaw);
  EXPECT_FALSE(a.start_pose().x == c.start_pose().x && a.start_pose().y == c.start_pose().y);
  EXPECT_DOUBLE_EQ(a.ground_truth().x, a.start_pose().x);
  EXPECT_DOUBLE_EQ(a.odometry().x, 0.0);  // odom starts at the start pose
}

TEST(SimulationTest, BlockedStartIsAnError) {
  const World world = testing::make_world(testing::room(8, 6), {}, Pose2{0.1, 3.0, 0.0});
  auto sim = Simulation::create(world, SimulationOptions{});
  ASSERT_FALSE(sim);
  EXPECT_EQ(sim.error().code, SimError::kStartBlocked);
}

TEST(SimulationTest, CameraFramesCarryGroundTruth) {
  Simulation sim = make_sim(office());
  const StepOutput out = sim.advance_to(Time(0));
  ASSERT_EQ(out.frames.size(), 1u);
  // From (1, 1) facing 0.6 rad the chair at (4, 2) is in view.
  ASSERT_EQ(out.frames[0].image.objects.size(), 1u);
  EXPECT_EQ(out.frames[0].image.objects[0].name, "chair");
  EXPECT_GT(out.frames[0].image.objects[0].pixel_area, 1000);
}

}  // namespace
}  // namespace vantage::sim
