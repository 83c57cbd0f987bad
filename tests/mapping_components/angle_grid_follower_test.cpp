// AngleGridFollower: the grid of a mapper rebuilt from its updates in any arrival order, with
// lost updates detected and repaired by the next snapshot.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/mapping/angle_grid.hpp>
#include <vantage/mapping/angle_grid_follower.hpp>

namespace vantage::mapping {
namespace {

// A circular room of radius 3 m around the origin, scanned from `pose` (360 beams, exact).
PlanarScan ring_scan(const Pose2& pose) {
  PlanarScan s;
  s.angle_min = -std::numbers::pi;
  s.angle_increment = 2.0 * std::numbers::pi / 360;
  s.range_min = 0.05;
  s.range_max = 10.0;
  for (int i = 0; i < 360; ++i) {
    const double a = pose.yaw + s.angle(static_cast<std::size_t>(i));
    // Distance from pose to the circle |p| = 3 along a.
    const double px = pose.x, py = pose.y, dx = std::cos(a), dy = std::sin(a);
    const double b = px * dx + py * dy, c = px * px + py * py - 9.0;
    s.ranges.push_back(static_cast<float>(-b + std::sqrt(b * b - c)));
  }
  return s;
}

// A mapper's updates: snapshot 0, then one incremental update per scan along a path, and a
// snapshot after every fourth.
struct Stream {
  AngleGrid grid = std::move(*AngleGrid::create({}));
  std::vector<AngleGridUpdate> updates;
  explicit Stream(int scans) {
    updates.push_back(grid.export_full());
    for (int k = 0; k < scans; ++k) {
      const Pose2 pose{-1.5 + 0.2 * k, 0.3 * std::sin(k), 0.1 * k};
      grid.insert_scan(ring_scan(pose), pose);
      updates.push_back(grid.export_changes());
      if (k % 4 == 3) updates.push_back(grid.export_full());
    }
  }
};

void expect_same(const AngleGrid& expected, const AngleGrid& actual) {
  EXPECT_EQ(actual.last_sequence(), expected.last_sequence());
  EXPECT_EQ(actual.export_full().tiles, expected.export_full().tiles);
}

AngleGridFollower follower() {
  return std::move(*AngleGridFollower::create());
}

TEST(AngleGridFollowerTest, InOrderStreamReproducesTheGrid) {
  const Stream stream(12);
  AngleGridFollower f = follower();
  EXPECT_EQ(f.grid(), nullptr);
  for (const AngleGridUpdate& u : stream.updates) {
    auto outcome = f.receive(u);
    ASSERT_TRUE(outcome) << outcome.error().message;
    EXPECT_EQ(*outcome, FollowOutcome::kApplied);
  }
  ASSERT_TRUE(f.synchronised());
  expect_same(stream.grid, *f.grid());
}

TEST(AngleGridFollowerTest, LateJoinerWithHistoryBeforeTheSnapshotCatchesUp) {
  const Stream stream(12);
  // It gets the incremental updates after snapshot index 10 first (history), then that
  // snapshot (latched), as a transient-local subscriber may.
  AngleGridFollower f = follower();
  std::size_t snapshot = 0;
  for (std::size_t i = 0; i < stream.updates.size(); ++i) {
    if (stream.updates[i].full && i >= 8) {
      snapshot = i;
      break;
    }
  }
  ASSERT_GT(snapshot, 0u);
  for (std::size_t i = snapshot - 3; i < stream.updates.size(); ++i) {
    if (stream.updates[i].full) continue;
    EXPECT_EQ(*f.receive(stream.updates[i]), FollowOutcome::kHeld);
  }
  EXPECT_FALSE(f.synchronised());
  EXPECT_EQ(*f.receive(stream.updates[snapshot]), FollowOutcome::kApplied);
  ASSERT_TRUE(f.synchronised());
  EXPECT_EQ(f.pending_count(), 0u);
  expect_same(stream.grid, *f.grid());
}

TEST(AngleGridFollowerTest, LostUpdateWaitsForTheNextSnapshot) {
  const Stream stream(12);
  AngleGridFollower f = follower();
  // Update 2 is lost on the link: 3 and 4 wait for the snapshot that follows 4.
  constexpr std::uint64_t kLost = 2;
  for (const AngleGridUpdate& u : stream.updates) {
    if (!u.full && u.sequence == kLost) continue;
    auto outcome = f.receive(u);
    ASSERT_TRUE(outcome);
    if (u.full) {
      EXPECT_EQ(*outcome, FollowOutcome::kApplied);
    } else if (u.sequence < kLost) {
      EXPECT_EQ(*outcome, FollowOutcome::kApplied) << u.sequence;
    } else if (u.sequence <= 4) {
      EXPECT_EQ(*outcome, FollowOutcome::kHeld) << u.sequence;
      EXPECT_TRUE(f.needs_full());
    }
  }
  ASSERT_TRUE(f.synchronised());
  expect_same(stream.grid, *f.grid());
}

TEST(AngleGridFollowerTest, DuplicatesAreIgnoredAndShuffledDeliveryConverges) {
  const Stream stream(16);
  std::vector<AngleGridUpdate> shuffled = stream.updates;
  std::mt19937_64 rng(7);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  AngleGridFollower f = follower();
  for (const AngleGridUpdate& u : shuffled) ASSERT_TRUE(f.receive(u));
  // After the shuffle the follower may lack the newest updates (a snapshot applied late takes
  // it back); the next snapshot brings it to the end, and a burst of repeated incremental
  // updates changes nothing.
  ASSERT_TRUE(f.receive(stream.grid.export_full()));
  for (const AngleGridUpdate& u : stream.updates) {
    if (u.full) continue;
    auto outcome = f.receive(u);
    ASSERT_TRUE(outcome);
    EXPECT_EQ(*outcome, FollowOutcome::kIgnored) << u.sequence;
  }
  ASSERT_TRUE(f.synchronised());
  expect_same(stream.grid, *f.grid());
}

TEST(AngleGridFollowerTest, MalformedSnapshotLeavesTheFollowerAsItWas) {
  const Stream stream(4);
  AngleGridFollower f = follower();
  for (const AngleGridUpdate& u : stream.updates) ASSERT_TRUE(f.receive(u));
  AngleGridUpdate bad = stream.grid.export_full();
  ASSERT_FALSE(bad.tiles.empty());
  bad.tiles.back().log_odds.pop_back();
  auto outcome = f.receive(bad);
  ASSERT_FALSE(outcome);
  EXPECT_EQ(outcome.error().code, AngleGridError::kBadTile);
  ASSERT_TRUE(f.synchronised());
  expect_same(stream.grid, *f.grid());
}

TEST(AngleGridFollowerTest, NewLayoutInASnapshotReplacesTheGrid) {
  const Stream stream(4);
  AngleGridFollower f = follower();
  for (const AngleGridUpdate& u : stream.updates) ASSERT_TRUE(f.receive(u));
  AngleGridOptions o;
  o.bins = 8;
  o.resolution = 0.05;
  AngleGrid other = std::move(*AngleGrid::create(o));
  other.insert_scan(ring_scan({0.5, 0.0, 0.0}), {0.5, 0.0, 0.0});
  const AngleGridUpdate first = other.export_changes();
  EXPECT_EQ(*f.receive(first), FollowOutcome::kHeld) << "another layout: wait for a snapshot";
  EXPECT_TRUE(f.needs_full());
  EXPECT_EQ(*f.receive(other.export_full()), FollowOutcome::kApplied);
  ASSERT_TRUE(f.synchronised());
  EXPECT_EQ(f.grid()->layout(), other.layout());
  expect_same(other, *f.grid());
}

}  // namespace
}  // namespace vantage::mapping
