#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include <vantage/sim/coco.hpp>
#include <vantage/sim/simulation.hpp>
#include <vantage/sim/world.hpp>
#include <vantage/sim/world_catalog.hpp>

#include "test_worlds.hpp"

namespace vantage::sim {
namespace {

using testing::room;
using testing::temp_folder;
using testing::write_room_map;
using testing::write_text;

constexpr const char* kObjectsHeader = "objects:\n";

TEST(WorldLoadTest, MapAloneIsAWorld) {
  const auto dir = temp_folder("map_only");
  write_room_map(dir, room(4.0, 3.0));
  auto world = World::load(dir);
  ASSERT_TRUE(world) << world.error().message;
  EXPECT_TRUE(world->objects().empty());
  EXPECT_EQ(world->placement_count(), 1);
  EXPECT_FALSE(world->start_pose().has_value());
  EXPECT_DOUBLE_EQ(world->wall_height(), 2.5);
  EXPECT_EQ(world->geometry().width, 80);
}

TEST(WorldLoadTest, MissingFolderIsReported) {
  auto world = World::load("/nonexistent/world");
  ASSERT_FALSE(world);
  EXPECT_EQ(world.error().code, SimError::kWorldFolder);
}

TEST(WorldLoadTest, MissingImageNamesTheImage) {
  const auto dir = temp_folder("missing_image");
  write_text(dir / "map.yaml",
             "image: gone.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
             "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  auto world = World::load(dir);
  ASSERT_FALSE(world);
  EXPECT_EQ(world.error().code, SimError::kMap);
  EXPECT_NE(world.error().message.find("gone.pgm"), std::string::npos) << world.error().message;
}

TEST(WorldLoadTest, MisspeltKeyNamesFileAndLine) {
  const auto dir = temp_folder("bad_key");
  write_room_map(dir, room(4.0, 3.0));
  write_text(dir / "objects.yaml", std::string(kObjectsHeader) +
                                       "  - name: box\n"
                                       "    box: [0.5, 0.5]\n"
                                       "    heigth: 0.5\n"
                                       "    height: 0.5\n"
                                       "    pose: [1, 1, 0]\n");
  auto world = World::load(dir);
  ASSERT_FALSE(world);
  EXPECT_EQ(world.error().code, SimError::kYaml);
  EXPECT_NE(world.error().message.find("objects.yaml:4"), std::string::npos)
      << world.error().message;
  EXPECT_NE(world.error().message.find("heigth"), std::string::npos) << world.error().message;
}

TEST(WorldLoadTest, MisspeltWorldKeyIsRejected) {
  const auto dir = temp_folder("bad_world_key");
  write_room_map(dir, room(4.0, 3.0));
  write_text(dir / "world.yaml", "name: x\nwall_hieght: 2.0\n");
  auto world = World::load(dir);
  ASSERT_FALSE(world);
  EXPECT_EQ(world.error().code, SimError::kYaml);
  EXPECT_NE(world.error().message.find("world.yaml:2"), std::string::npos) << world.error().message;
}

TEST(WorldLoadTest, UnknownClassIsRejected) {
  const auto dir = temp_folder("unknown_class");
  write_room_map(dir, room(4.0, 3.0));
  write_text(
      dir / "objects.yaml",
      std::string(kObjectsHeader) +
          "  - {name: a, class: chair, box: [0.5, 0.5], height: 1, pose: [1, 1, 0]}\n"
          "  - {name: b, class: flux capacitor, cylinder: 0.2, height: 1, pose: [2, 1, 0]}\n");
  auto world = World::load(dir);
  ASSERT_FALSE(world);
  EXPECT_EQ(world.error().code, SimError::kUnknownClass);
  EXPECT_NE(world.error().message.find("objects.yaml:3"), std::string::npos)
      << world.error().message;
}

TEST(WorldLoadTest, ObjectOutsideTheMapIsRejected) {
  const auto dir = temp_folder("outside");
  write_room_map(dir, room(4.0, 3.0));
  write_text(dir / "objects.yaml",
             std::string(kObjectsHeader) +
                 "  - {name: a, box: [0.5, 0.5], height: 1, pose: [3.9, 1, 0]}\n");
  auto world = World::load(dir);
  ASSERT_FALSE(world);
  EXPECT_EQ(world.error().code, SimError::kObjectOutsideMap);
  EXPECT_NE(world.error().message.find("objects.yaml:2"), std::string::npos)
      << world.error().message;
}

TEST(WorldLoadTest, PlacementsPoseObjectsAndStart) {
  const auto dir = temp_folder("placements");
  write_room_map(dir, room(6.0, 4.0));
  write_text(dir / "world.yaml", "wall_height: 2.0\nstart: [1.0, 1.0, 0.0]\n");
  write_text(dir / "objects.yaml",
             std::string(kObjectsHeader) +
                 "  - {name: desk, box: [1.0, 0.5], height: 0.7, pose: [3, 3, 0]}\n"
                 "  - {name: ball, class: sports ball, cylinder: 0.1, height: 0.2, sides: all}\n"
                 "  - {name: tv, class: tv, box: [0.1, 0.8], height: 0.5, z: 0.7, sides: [front]}\n"
                 "placements:\n"
                 "  - poses: {ball: [2, 1, 0], tv: [5, 2, 3.14159]}\n"
                 "  - poses: {ball: [4, 1, 0], tv: [1, 2, 0]}\n"
                 "    start: [2.0, 2.0, 1.0]\n");
  auto first = World::load(dir);
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_EQ(first->placement_count(), 2);
  EXPECT_DOUBLE_EQ(first->objects()[1].pose.x, 2.0);
  EXPECT_DOUBLE_EQ(first->start_pose()->x, 1.0);
  EXPECT_EQ(first->objects()[2].sides, side::kFront);
  EXPECT_DOUBLE_EQ(first->objects()[2].z, 0.7);
  auto second = World::load(dir, 2);
  ASSERT_TRUE(second) << second.error().message;
  EXPECT_DOUBLE_EQ(second->objects()[1].pose.x, 4.0);
  EXPECT_DOUBLE_EQ(second->objects()[0].pose.x, 3.0);  // fixed furniture keeps its pose
  EXPECT_DOUBLE_EQ(second->start_pose()->yaw, 1.0);
  auto third = World::load(dir, 3);
  ASSERT_FALSE(third);
  EXPECT_EQ(third.error().code, SimError::kPlacement);
}

TEST(WorldLoadTest, ObjectWithoutPoseInPlacementIsRejected) {
  const auto dir = temp_folder("no_pose");
  write_room_map(dir, room(6.0, 4.0));
  write_text(dir / "objects.yaml",
             std::string(kObjectsHeader) +
                 "  - {name: ball, class: sports ball, cylinder: 0.1, height: 0.2}\n"
                 "placements:\n"
                 "  - poses: {}\n");
  auto world = World::load(dir);
  ASSERT_FALSE(world);
  EXPECT_EQ(world.error().code, SimError::kPlacement);
}

TEST(WorldTest, UnknownAndOutsideCellsAreSolid) {
  auto map = room(4.0, 3.0);
  map.at({10, 10}) = grid::kUnknown;
  const World world = testing::make_world(map);
  EXPECT_TRUE(world.solid({10, 10}));
  EXPECT_FALSE(world.solid({11, 10}));
  EXPECT_TRUE(world.solid({-1, 5}));
  EXPECT_TRUE(world.solid({80, 5}));
  // A ray towards the unknown cell stops at it.
  const RayHit hit = world.cast({0.3 + 0.025, 0.525}, {1.0, 0.0}, 10.0, 0.2);
  EXPECT_NEAR(hit.distance, 0.5 - 0.325, 1e-9);
}

TEST(WorldTest, CarvingFreesCellsUnderObjects) {
  auto map = room(4.0, 3.0);
  for (int y = 20; y < 30; ++y) {
    for (int x = 20; x < 30; ++x) map.at({x, y}) = grid::kOccupied;  // furniture drawn as a wall
  }
  WorldProperties p;
  p.carve_objects = 0.05;
  auto world = World::create(map, p, {testing::box("table", "", {1.25, 1.25, 0.0}, 0.5, 0.5, 0.7)});
  ASSERT_TRUE(world) << world.error().message;
  EXPECT_FALSE(world->solid({25, 25}));
  EXPECT_FALSE(world->solid({20, 20}));
  EXPECT_TRUE(world->solid({0, 0}));
}

TEST(StartPoseTest, DrawnFromTheLargestRegionDeterministically) {
  // Two rooms split by a wall at x = 2 m: the left one 2 x 3 m, the right one 6 x 3 m.
  auto map = room(8.0, 3.0);
  for (int y = 0; y < map.geometry.height; ++y) map.at({40, y}) = grid::kOccupied;
  const World world = testing::make_world(map);
  std::set<std::pair<double, double>> cells;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    auto start = world.choose_start(0.35, seed);
    ASSERT_TRUE(start) << start.error().message;
    EXPECT_GT(start->x, 2.05 + 0.35);
    EXPECT_FALSE(world.disc_collides(start->translation(), 0.35 - 1e-6, 1.0));
    auto again = world.choose_start(0.35, seed);
    EXPECT_EQ(start->x, again->x);
    EXPECT_EQ(start->yaw, again->yaw);
    cells.insert({start->x, start->y});
  }
  EXPECT_GT(cells.size(), 4u);
}

TEST(StartPoseTest, NoRoomForTheRobotIsAnError) {
  const World world = testing::make_world(room(0.5, 0.5));
  auto start = world.choose_start(0.35, 1);
  ASSERT_FALSE(start);
  EXPECT_EQ(start.error().code, SimError::kNoFreeSpace);
}

TEST(ShippedWorldsTest, EveryWorldAndPlacementLoadsAndStartsFree) {
  const std::filesystem::path root = VANTAGE_SOURCE_DIR "/config/worlds";
  int worlds = 0;
  for (const auto& entry : std::filesystem::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    ++worlds;
    auto first = World::load(entry.path());
    ASSERT_TRUE(first) << first.error().message;
    for (int p = 1; p <= first->placement_count(); ++p) {
      auto world = World::load(entry.path(), p);
      ASSERT_TRUE(world) << world.error().message;
      for (const SimObject& o : world->objects()) {
        EXPECT_TRUE(o.object_class.empty() || is_coco_class(o.object_class)) << o.name;
      }
      auto sim = Simulation::create(std::move(*world), SimulationOptions{});
      EXPECT_TRUE(sim) << entry.path() << " placement " << p << ": "
                       << (sim ? "" : sim.error().message);
    }
  }
  EXPECT_GE(worlds, 4);
}

TEST(ShippedWorldsTest, PerchOfficeHasFiveCocoObjectsInFourTrials) {
  for (int trial = 1; trial <= 4; ++trial) {
    auto world = World::load(VANTAGE_SOURCE_DIR "/config/worlds/perch_office", trial);
    ASSERT_TRUE(world) << world.error().message;
    EXPECT_EQ(world->placement_count(), 4);
    int coco = 0;
    for (const SimObject& o : world->objects()) {
      if (o.object_class.empty()) continue;
      ++coco;
      EXPECT_NE(o.sides, side::kAll) << o.name << " should be recognisable from some sides only";
    }
    EXPECT_EQ(coco, 5);
  }
}

TEST(ShippedWorldsTest, SmallHouseKeepsItsModels) {
  auto world = World::load(VANTAGE_SOURCE_DIR "/config/worlds/aws_small_house");
  ASSERT_TRUE(world) << world.error().message;
  // 87 model instances, less the floor, walls, doors, rugs and a handle, plus a sofa's chaise.
  EXPECT_EQ(world->objects().size(), 77u);
  std::set<std::string> classes;
  for (const SimObject& o : world->objects()) classes.insert(o.object_class);
  for (const char* c : {"bed", "chair", "couch", "tv", "refrigerator", "sports ball"}) {
    EXPECT_TRUE(classes.count(c)) << c;
  }
}

TEST(WorldCatalogTest, NamesAreShippedWorldsAndSlashesMakePaths) {
  const std::filesystem::path root = VANTAGE_SOURCE_DIR "/config/worlds";
  const auto names = list_worlds(root);
  EXPECT_EQ(names,
            (std::vector<std::string>{"aces", "aws_small_house", "intel_lab", "perch_office"}));
  auto by_name = find_world("perch_office", root);
  ASSERT_TRUE(by_name) << by_name.error().message;
  EXPECT_EQ(*by_name, root / "perch_office");
  // A folder outside the catalogue, given by path.
  const auto dir = testing::temp_folder("catalog");
  testing::write_room_map(dir, testing::room(3, 3));
  auto by_path = find_world(dir.string(), root);
  ASSERT_TRUE(by_path) << by_path.error().message;
  EXPECT_EQ(*by_path, dir);
  EXPECT_TRUE(World::load(*by_path).has_value());
}

TEST(WorldCatalogTest, UnknownWorldListsTheShippedOnes) {
  const std::filesystem::path root = VANTAGE_SOURCE_DIR "/config/worlds";
  auto unknown = find_world("perch_ofice", root);
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, SimError::kWorldFolder);
  EXPECT_NE(unknown.error().message.find("unknown world 'perch_ofice'"), std::string::npos);
  EXPECT_NE(unknown.error().message.find("perch_office"), std::string::npos);
  auto not_a_world = find_world(VANTAGE_SOURCE_DIR "/config", root);
  ASSERT_FALSE(not_a_world);
  EXPECT_NE(not_a_world.error().message.find("not a world folder"), std::string::npos);
}

}  // namespace
}  // namespace vantage::sim
