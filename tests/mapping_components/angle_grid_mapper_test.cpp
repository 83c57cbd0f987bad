// AngleGridMapper driven by the simulated robot: its message stream rebuilds its grid exactly in
// followers that joined at any time, the flat grid comes at most once a second, a panorama's
// horizon is inserted, and bad parameters are rejected.

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/container.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/executor.hpp>
#include <vantage/mapping/angle_grid_follower.hpp>
#include <vantage/mapping/components/angle_grid_mapper.hpp>
#include <vantage/mapping/convert/angle_grid.hpp>
#include <vantage/mapping/convert/panorama.hpp>

#include "component_test_support.hpp"
#include "sim_robot.hpp"
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <vantage_msgs/msg/angle_grid.hpp>
#include <vantage_msgs/msg/panorama.hpp>

namespace vantage::mapping {
namespace {

using AngleGridMsg = vantage_msgs::msg::AngleGrid;

// A node that rebuilds the grid from angle_grid/full and angle_grid only.
struct FollowerNode {
  FollowerNode(const std::shared_ptr<Context>& context, const std::string& name, bool durable)
      : node(name, testing::sim_node_options(context)),
        follower(std::move(*AngleGridFollower::create())) {
    const QoS updates =
        durable ? QoS{}.reliable().transient_local().keep_all() : QoS{}.reliable().keep_all();
    incremental = node.create_subscription<AngleGridMsg>(
        "/angle_grid", updates, [this](const AngleGridMsg& m) { take(m); });
    full = node.create_subscription<AngleGridMsg>("/angle_grid/full",
                                                  durable ? QoS::latched() : QoS{}.reliable(),
                                                  [this](const AngleGridMsg& m) { take(m); });
  }
  void take(const AngleGridMsg& m) {
    ++messages;
    if (m.full()) ++fulls;
    auto update = convert::from_message(m);
    ASSERT_TRUE(update) << update.error().message;
    auto outcome = follower.receive(std::move(*update));
    ASSERT_TRUE(outcome) << outcome.error().message;
    if (*outcome == FollowOutcome::kHeld) ++held;
  }

  Node node;
  AngleGridFollower follower;
  std::shared_ptr<Subscription<AngleGridMsg>> incremental;
  std::shared_ptr<Subscription<AngleGridMsg>> full;
  int messages = 0, fulls = 0, held = 0;
};

// An 8 m x 6 m room (inner wall faces at 0.05 and 7.95, 5.95 m); the robot starts at (2, 2).
sim::World test_room() {
  return testing::room_world(8.0, 6.0, Pose2{2.0, 2.0, 0.0});
}

// A node that sends a fixed drive pattern on cmd_vel every 0.1 s.
struct Driver {
  explicit Driver(const std::shared_ptr<Context>& context)
      : node("driver", testing::sim_node_options(context)) {
    publisher = node.create_publisher<geometry_msgs::msg::Twist>("/cmd_vel");
    timer = node.create_timer(std::chrono::milliseconds(100), [this] {
      geometry_msgs::msg::Twist t;
      t.linear().x(0.3);
      t.angular().z(0.5 * std::sin(0.7 * node.now().seconds()));
      publisher->publish(t);
    });
  }
  Node node;
  std::shared_ptr<Publisher<geometry_msgs::msg::Twist>> publisher;
  std::shared_ptr<Timer> timer;
};

std::unique_ptr<AngleGridMapper> make_mapper(const std::shared_ptr<Context>& context,
                                             testing::Parameters parameters) {
  std::unique_ptr<Node> node =
      testing::make_component("vantage::mapping::AngleGridMapper", context, parameters);
  auto* mapper = dynamic_cast<AngleGridMapper*>(node.get());
  EXPECT_NE(mapper, nullptr);
  if (mapper == nullptr) return nullptr;
  node.release();
  return std::unique_ptr<AngleGridMapper>(mapper);
}

void expect_same_grid(const AngleGrid& expected, const AngleGrid& actual) {
  EXPECT_EQ(actual.layout(), expected.layout());
  EXPECT_EQ(actual.last_sequence(), expected.last_sequence());
  const AngleGridUpdate e = expected.export_full(), a = actual.export_full();
  ASSERT_EQ(a.tiles.size(), e.tiles.size());
  for (std::size_t i = 0; i < e.tiles.size(); ++i) {
    EXPECT_EQ(a.tiles[i], e.tiles[i]) << "tile (" << e.tiles[i].x << ", " << e.tiles[i].y << ")";
  }
}

TEST(AngleGridMapperTest, FollowersRebuildTheGridExactlyFromTheMessages) {
  auto context = testing::make_context();
  testing::SimRobot robot(testing::sim_node_options(context), test_room(),
                          {.publish_camera = false});
  Driver driver(context);
  auto mapper =
      make_mapper(context, {{"use_scan", true}, {"update_period_s", 0.2}, {"full_period_s", 1.0}});
  ASSERT_TRUE(mapper);
  FollowerNode early(context, "early", true);
  SimulationExecutor executor({.clock_publish_period = Duration(0)}, context);
  robot.add_to(executor);
  for (Node* n : {&driver.node, static_cast<Node*>(mapper.get()), &early.node}) {
    executor.add_node(*n);
  }
  executor.run_until(Time::from_seconds(2.3));
  // Two late joiners: one with history (transient local), one without, which must wait for the
  // next snapshot.
  FollowerNode durable(context, "durable", true);
  FollowerNode volatile_joiner(context, "volatile", false);
  executor.add_node(durable.node);
  executor.add_node(volatile_joiner.node);
  executor.run_until(Time::from_seconds(2.35));
  EXPECT_TRUE(durable.follower.synchronised()) << "snapshot and history arrive at once";
  EXPECT_FALSE(volatile_joiner.follower.synchronised()) << "no snapshot yet";
  executor.run_until(Time::from_seconds(5.0));
  // No more scans: the mapper sends what is left, and the followers catch up.
  robot.remove_from(executor);
  executor.run_until(Time::from_seconds(5.5));

  const AngleGrid* grid = mapper->grid();
  ASSERT_NE(grid, nullptr);
  EXPECT_GT(mapper->scans_inserted(), 150u);
  EXPECT_EQ(mapper->scans_dropped(), 0u);
  EXPECT_EQ(grid->changed_tile_count(), 0u) << "everything was sent";
  EXPECT_EQ(grid->tile_count(), 6u) << "the room spans 3 x 2 tiles of 3.2 m";
  EXPECT_GT(grid->last_sequence(), 15u);
  for (FollowerNode* f : {&early, &durable, &volatile_joiner}) {
    SCOPED_TRACE(f->node.name());
    ASSERT_TRUE(f->follower.synchronised());
    ASSERT_NE(f->follower.grid(), nullptr);
    expect_same_grid(*grid, *f->follower.grid());
  }
  EXPECT_EQ(early.held, 0);
  EXPECT_GT(volatile_joiner.held, 0) << "it waited for a snapshot";

  // The walls: a cell just inside the +x wall was seen from inside (bins of rays travelling +x).
  const grid::CellIndex wall = grid->cell_at({7.97, 2.0});
  const grid::CellIndex inside = grid->cell_at({4.0, 3.0});
  float seen = 0.0f;
  for (int b = 0; b < grid->options().bins; ++b) seen = std::max(seen, grid->log_odds(wall, b));
  EXPECT_GT(seen, 0.0f);
  EXPECT_GT(grid->log_odds(wall, 0) + grid->log_odds(wall, 3), 0.0f);
  EXPECT_LE(grid->log_odds(wall, 1), 0.0f) << "a +x wall is never seen from outside";
  EXPECT_LE(grid->log_odds(wall, 2), 0.0f);
  for (int b = 0; b < grid->options().bins; ++b) EXPECT_LT(grid->log_odds(inside, b), 0.0f);
}

TEST(AngleGridMapperTest, FlatGridComesAtMostOncePerSecondAndShowsTheRoom) {
  auto context = testing::make_context();
  testing::SimRobot robot(testing::sim_node_options(context), test_room(),
                          {.publish_camera = false});
  Driver driver(context);
  auto mapper = make_mapper(context, {{"use_scan", true}});
  ASSERT_TRUE(mapper);
  Node listener("listener", testing::sim_node_options(context));
  std::vector<Time> arrivals;
  std::shared_ptr<const nav_msgs::msg::OccupancyGrid> last;
  auto sub = listener.create_subscription<nav_msgs::msg::OccupancyGrid>(
      "/angle_grid/flat", QoS::latched(),
      [&](std::shared_ptr<const nav_msgs::msg::OccupancyGrid> m) {
        arrivals.push_back(listener.now());
        last = std::move(m);
      });
  SimulationExecutor executor({.clock_publish_period = Duration(0)}, context);
  robot.add_to(executor);
  for (Node* n : {&driver.node, static_cast<Node*>(mapper.get()), &listener}) {
    executor.add_node(*n);
  }
  executor.run_until(Time::from_seconds(4.5));
  ASSERT_GE(arrivals.size(), 3u);
  for (std::size_t i = 1; i < arrivals.size(); ++i) {
    EXPECT_GE(to_seconds(arrivals[i] - arrivals[i - 1]), 1.0 - 1e-9);
  }
  // Nothing changes once the robot stops: no more flat grids.
  robot.remove_from(executor);
  executor.run_until(Time::from_seconds(6.0));
  const std::size_t count = arrivals.size();
  executor.run_until(Time::from_seconds(9.0));
  EXPECT_EQ(arrivals.size(), count);

  ASSERT_TRUE(last);
  EXPECT_EQ(last->header().frame_id(), "map");
  auto flat = convert::from_message(*last);
  ASSERT_TRUE(flat) << flat.error().message;
  const auto value = [&](double x, double y) { return flat->at(flat->geometry.cell_at({x, y})); };
  EXPECT_GE(value(7.97, 2.0), 51) << "the +x wall";
  EXPECT_GE(value(0.03, 2.0), 51) << "the -x wall";
  EXPECT_LE(value(4.0, 3.0), 49) << "free inside";
  EXPECT_GE(value(4.0, 3.0), 0);
  EXPECT_EQ(value(-0.5, 2.0), -1) << "unknown beyond the wall";
}

/// A 720-column panorama at (1.05, 2.05) m, 0.45 m up, facing `yaw`, of a circular wall 2 m
/// away all around, stitched from `frames` frames.
Panorama ring_panorama(double yaw, int frames) {
  const auto projection = CylindricalProjection::from_fov(720, -0.2, 0.2);
  EXPECT_TRUE(projection.has_value());
  Panorama p;
  p.stamp = Time::from_seconds(1.0);
  p.end_stamp = Time::from_seconds(26.0);
  p.pose =
      Eigen::Translation3d(1.05, 2.05, 0.45) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  p.projection = *projection;
  p.rgb = cv::Mat(projection->rows, projection->columns, CV_8UC3, cv::Scalar::all(90));
  p.depth = cv::Mat(projection->rows, projection->columns, CV_16UC1, cv::Scalar::all(2000));
  p.frame_count = frames;
  return p;
}

/// A mapper (without footprint clearing) and a node that publishes panoramas to it.
struct PanoramaFeed {
  explicit PanoramaFeed(testing::Parameters parameters)
      : context(testing::make_context()),
        mapper(make_mapper(context, std::move(parameters))),
        source("source", testing::sim_node_options(context)),
        publisher(source.create_publisher<vantage_msgs::msg::Panorama>(
            "/panorama", QoS{}.reliable().keep_last(4))),
        executor({.clock_publish_period = Duration(0)}, context) {
    if (mapper) executor.add_node(*mapper);
    executor.add_node(source);
  }
  /// Publishes `p` and runs until the mapper has taken it.
  void insert(const Panorama& p) {
    auto msg = convert::to_message(p, 5);
    ASSERT_TRUE(msg);
    publisher->publish(std::move(*msg));
    executor.run_until(executor.now() + from_seconds(0.1));
  }

  std::shared_ptr<Context> context;
  std::unique_ptr<AngleGridMapper> mapper;
  Node source;
  std::shared_ptr<Publisher<vantage_msgs::msg::Panorama>> publisher;
  SimulationExecutor executor;
};

TEST(AngleGridMapperTest, PanoramaHorizonIsInsertedFromItsCentre) {
  PanoramaFeed feed({{"use_scan", false}, {"footprint_radius", 0.0}});
  ASSERT_TRUE(feed.mapper);
  // A panorama at (1.05, 2.05) facing -x, seeing a circular wall 2 m away all around: with 720
  // columns and 4 columns per beam, beam i of its planar scan travels at 1 + 2 i degrees.
  feed.insert(ring_panorama(std::numbers::pi, 72));

  const AngleGridMapper* mapper = feed.mapper.get();
  const AngleGrid& grid = *mapper->grid();
  EXPECT_EQ(mapper->panoramas_inserted(), 1u);
  const auto end = [](double degrees) {
    const double a = degrees * std::numbers::pi / 180.0;
    return Eigen::Vector2d(1.05 + 2.0 * std::cos(a), 2.05 + 2.0 * std::sin(a));
  };
  // The beam at 1 degree (bin 0 of 4) ends in the cell east of the centre, the one at 91
  // degrees (bin 1) north of it; nothing travelling the other way saw them.
  const grid::CellIndex east = grid.cell_at(end(1.0));
  EXPECT_GT(grid.log_odds(east, 0), 0.0f);
  EXPECT_EQ(grid.log_odds(east, 1), 0.0f);
  EXPECT_EQ(grid.log_odds(east, 2), 0.0f);
  const grid::CellIndex north = grid.cell_at(end(91.0));
  EXPECT_GT(grid.log_odds(north, 1), 0.0f);
  EXPECT_EQ(grid.log_odds(north, 3), 0.0f);
  // Between the centre and the wall: free in every bin.
  for (int b = 0; b < 4; ++b) EXPECT_LT(grid.log_odds(grid.cell_at({2.05, 2.05}), b), 0.0f);
}

// 72 frames of a 58 degree camera see every direction about 12 times: the panorama counts as
// that many observations, as inserting each frame's horizon would; 6 frames count once.
TEST(AngleGridMapperTest, PanoramaWeighsAsMuchAsTheFramesThatSawEachDirection) {
  for (const int frames : {72, 6}) {
    SCOPED_TRACE(frames);
    PanoramaFeed feed({{"footprint_radius", 0.0}});
    ASSERT_TRUE(feed.mapper);
    feed.insert(ring_panorama(0.0, frames));

    const AngleGrid& grid = *feed.mapper->grid();
    const float free = grid.log_odds(grid.cell_at({2.05, 2.05}), 0);
    const float wall = grid.log_odds(grid.cell_at({3.05, 2.06}), 0);
    if (frames == 72) {
      EXPECT_FLOAT_EQ(free, -2.0f) << "as free as the grid gets";
      EXPECT_FLOAT_EQ(wall, 3.5f) << "as occupied as the grid gets";
    } else {
      EXPECT_FLOAT_EQ(free, -0.5f) << "one miss";
      EXPECT_FLOAT_EQ(wall, 0.85f) << "one hit";
    }
  }
}

TEST(MappingComponentsTest, BadParametersAreRejectedByTheContainer) {
  auto context = testing::make_context();
  SimulationExecutor executor({.clock_publish_period = Duration(0)}, context);
  ComponentContainer container("container", context, executor, testing::loader());
  struct Case {
    const char* class_name;
    const char* parameter;
    ParameterValue value;
    const char* says;
  };
  const std::vector<Case> cases = {
      {"vantage::mapping::AngleGridMapper", "bins", std::int64_t{0}, "bins"},
      {"vantage::mapping::AngleGridMapper", "tile_size", std::int64_t{48}, "tile_size"},
      {"vantage::mapping::AngleGridMapper", "flat_period_s", 0.5, "flat_period_s"},
      {"vantage::mapping::AngleGridMapper", "camera.depth_min", 6.0, "camera.depth_min"},
      {"vantage::mapping::AngleGridMapper", "no_such_option", 1.0, "no_such_option"},
      {"vantage::mapping::PanoramaCapture", "angular_speed", 10.0, "angular_speed"},
      {"vantage::mapping::PanoramaCapture", "max_depth", 0.3, "max_depth"},
      {"vantage::mapping::PanoramaCapture", "elevation_min", 0.5, "elevation_min"},
      {"vantage::mapping::PanoramaMap3D", "resolution", 0.0, "resolution"},
      {"vantage::mapping::PanoramaMap3D", "probability_hit", 0.4, "probability_hit"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.class_name) + " " + c.parameter);
    ComponentSpec spec;
    spec.class_name = c.class_name;
    spec.parameters = {{c.parameter, c.value, "test"}};
    auto loaded = container.load(spec);
    ASSERT_FALSE(loaded);
    EXPECT_EQ(loaded.error().code, ComponentError::kConfiguration);
    EXPECT_NE(loaded.error().message.find(c.says), std::string::npos) << loaded.error().message;
  }
  // And with the defaults, all three load.
  for (const char* name : {"vantage::mapping::AngleGridMapper", "vantage::mapping::PanoramaCapture",
                           "vantage::mapping::PanoramaMap3D"}) {
    ComponentSpec spec;
    spec.class_name = name;
    auto loaded = container.load(spec);
    EXPECT_TRUE(loaded) << name << ": " << (loaded ? "" : loaded.error().message);
  }
}

}  // namespace
}  // namespace vantage::mapping
