// vantage explore end to end: the real tool, the real components, a shipped world.

#include <cstdio>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "tool_run.hpp"

namespace {

using ::testing::HasSubstr;
using vantage::test::ToolRun;

ToolRun vantage(const std::string& arguments) {
  return vantage::test::run_vantage(arguments);
}

std::filesystem::path fresh_folder(const std::string& name) {
  return vantage::test::fresh_folder("vantage_explore_" + name);
}

TEST(ExploreCommandTest, ShortMissionWritesTheRunFolder) {
  const auto out = fresh_folder("short");
  const ToolRun run =
      vantage("explore --world perch_office --trial 2 --budget-s 75 --seed 3 --out " +
              out.string() + " --log-level warn");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("wrote " + (out / "summary.json").string()));
  const YAML::Node s = YAML::LoadFile((out / "summary.json").string());
  EXPECT_EQ(s["world"].as<std::string>(), "perch_office");
  EXPECT_EQ(s["trial"].as<int>(), 2);
  EXPECT_EQ(s["planner"].as<std::string>(), "csqmi");
  EXPECT_EQ(s["seed"].as<int>(), 3);
  EXPECT_EQ(s["stop_reason"].as<std::string>(), "time_budget");
  EXPECT_GE(s["sim_time_s"].as<double>(), 75.0);
  // The first panorama is taken where the robot starts, then it drives to the next goal.
  ASSERT_GE(s["panoramas"].as<int>(), 1);
  EXPECT_EQ(s["captures"].size(), static_cast<std::size_t>(s["panoramas"].as<int>()));
  EXPECT_GT(s["path_length_m"].as<double>(), 1.0);
  EXPECT_GT(s["explored_area_m2"].as<double>(), 8.0);  // what the camera saw of the corridor
  ASSERT_GE(s["timeline"].size(), 7u);                   // every 10 s and at each capture
  EXPECT_LE(s["timeline"][0]["time_s"].as<double>(), 10.0);
  EXPECT_EQ(s["budget_s"].as<double>(), 75.0);
  EXPECT_EQ(s["collisions"].as<int>(), 0);
  // SLAM against the ground truth, once a second: a short mission stays within a few cm.
  EXPECT_GE(s["localization_samples"].as<int>(), 70);
  EXPECT_LT(s["localization_rms_m"].as<double>(), 0.1);
  EXPECT_LE(s["localization_rms_m"].as<double>(), s["localization_max_m"].as<double>());
  EXPECT_LT(s["localization_rms_yaw_rad"].as<double>(), 0.05);
  EXPECT_EQ(s["objects_in_world"].as<int>(), 5);
  EXPECT_EQ(s["objects"].size(), 5u);
  for (const char* file : {"map.png", "angle_grid.yaml", "angle_grid.pgm", "map.yaml", "map.pgm",
                           "objects.json", "path.txt", "map.ot", "panorama_0001.json",
                           "panorama_0001_rgb.png", "panorama_0001_depth.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out / file)) << file;
  }
  std::filesystem::remove_all(out);
}

TEST(ExploreCommandTest, UnknownPlannerIsRefusedBeforeTheMissionStarts) {
  const auto out = fresh_folder("planner");
  const ToolRun run = vantage("explore --planner nearest_cheese --out " + out.string());
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_THAT(run.output, HasSubstr("nearest_cheese"));
  EXPECT_THAT(run.output, HasSubstr("frontier"));  // the known planners are listed
  EXPECT_FALSE(std::filesystem::exists(out / "summary.json"));
  std::filesystem::remove_all(out);
}

TEST(ExploreCommandTest, UnknownWorldIsRefusedNamingTheShippedWorlds) {
  const ToolRun run = vantage("explore --world atlantis --out " + fresh_folder("world").string());
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_THAT(run.output, HasSubstr("atlantis"));
  EXPECT_THAT(run.output, HasSubstr("perch_office"));
}

TEST(ExploreCommandTest, MalformedOptionsAreUsageErrors) {
  EXPECT_EQ(vantage("explore --bins zero").exit_code, 2);
  EXPECT_EQ(vantage("explore --budget-s -5").exit_code, 2);
  EXPECT_EQ(vantage("explore -p slam").exit_code, 2);
  const ToolRun run = vantage("explore -p nobody.x:=1");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.output, HasSubstr("no component named 'nobody'"));
}

// One side of a split mission takes the whole mission's options (those of the other side are
// left to it), refuses what cannot work, and says which side it waits for.
TEST(ExploreCommandTest, EachSideOfASplitMissionChecksItsOptions) {
  ToolRun run = vantage("explore --role tower");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.output, HasSubstr("--role takes both, robot or base"));
  run = vantage("explore --role robot --real-time-factor 0");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.output, HasSubstr("cannot keep up"));
  run = vantage("explore --role base --real-time-factor 2");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.output, HasSubstr("robot's clock"));
  run = vantage("explore --role base -p nobody.x:=1");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.output, HasSubstr("no component named 'nobody'"));
  // Alone, the robot side waits for a base station and says so when none comes. The SLAM and
  // detector options go to their sides without complaint.
  run = vantage(
      "explore --role robot --wait-s 1 -p detector.sim.seed:=3 -p slam.particles:=10 --out " +
      (std::filesystem::temp_directory_path() / "vantage_explore_lonely_robot").string());
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_THAT(run.output, HasSubstr("no base station on DDS domain"));
}

}  // namespace
