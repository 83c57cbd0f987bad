#include "slam_eval.hpp"

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace vantage::slam {
namespace {

const std::string kData = std::string(VANTAGE_SOURCE_DIR) + "/tests/data/slam/";

struct ToolRun {
  int code = 0;
  std::string out;
  std::string err;
};

ToolRun run(std::vector<std::string> args) {
  args.insert(args.begin(), "slam-eval");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::ostringstream out, err;
  ToolRun r;
  r.code = slam_eval_main(static_cast<int>(argv.size()), argv.data(), out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

class SlamEvalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("vantage_slam_eval_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(SlamEvalTest, BadArgumentsPrintUsageAndExitTwo) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {},
           {"--log", "x.log"},
           {"--log", "x.log", "--relations", "r", "--particles", "many"},
           {"--log", "x.log", "--relations", "r", "--particles", "0"},
           {"--log", "x.log", "--relations", "r", "--odometry", "magic"},
           {"--log", "x.log", "--relations", "r", "--frobnicate", "1"},
           {"--log", "x.log", "--relations"},
       }) {
    const ToolRun r = run(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("usage: slam-eval"), std::string::npos) << r.err;
  }
  EXPECT_NE(run({"--log", "x.log"}).err.find("--relations FILE is required"), std::string::npos);
  EXPECT_EQ(run({"--help"}).code, 0);
}

TEST_F(SlamEvalTest, MissingOrMalformedFilesFailWithTheirName) {
  const ToolRun missing =
      run({"--log", "/nonexistent/intel.log", "--relations", kData + "intel.relations"});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/intel.log"), std::string::npos) << missing.err;

  const auto log = dir_ / "bad.log";
  std::ofstream(log) << "ODOM 0 0 0 0 0 0 1 host 1\nODOM 0 0 0 0 0 0 2 host 2\nFLASER 2 1.0 oops\n";
  const ToolRun malformed = run({"--log", log.string(), "--relations", kData + "intel.relations"});
  EXPECT_EQ(malformed.code, 1);
  EXPECT_NE(malformed.err.find("bad.log:3:"), std::string::npos) << malformed.err;

  const ToolRun no_relations =
      run({"--log", kData + "intel.gfs.log", "--relations", (dir_ / "none.relations").string()});
  EXPECT_EQ(no_relations.code, 1);
  EXPECT_NE(no_relations.err.find("none.relations"), std::string::npos) << no_relations.err;
}

TEST_F(SlamEvalTest, ShortRunWritesTrajectoryMapsAndJson) {
  const auto out = dir_ / "out";
  const auto json = dir_ / "figures.json";
  const ToolRun r = run({"--log", kData + "intel.gfs.log", "--relations", kData + "intel.relations",
                         "--particles", "8", "--seed", "3", "--max-scans", "150", "--out",
                         out.string(), "--json", json.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("log laser-line poses"), std::string::npos) << r.out;
  for (const char* file : {"trajectory.txt", "map.pgm", "map.yaml", "map.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out / file)) << file;
  }
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key :
       {"relations_used", "trans_error_mean_m", "trans_error_std_m", "rot_error_mean_deg",
        "rot_error_std_deg", "scans_processed", "ms_per_scan", "peak_rss_mb"}) {
    const std::regex number(std::string("\"") + key + "\": [0-9]+(\\.[0-9]+)?");
    EXPECT_TRUE(std::regex_search(text, number)) << key << " in " << text;
  }
  EXPECT_NE(text.find("\"log_poses\": {\"relations_used\""), std::string::npos) << text;
  // The trajectory has one line per processed scan after its header.
  std::ifstream t(out / "trajectory.txt");
  std::string line;
  int lines = 0;
  while (std::getline(t, line)) lines += line.starts_with("#") ? 0 : 1;
  EXPECT_GT(lines, 100);
  EXPECT_LE(lines, 150);
  EXPECT_FALSE(std::regex_search(text, std::regex("\"relations_used\": 0,")));
}

TEST_F(SlamEvalTest, RunWithoutRelationsReportsZeroUsed) {
  const auto json = dir_ / "figures.json";
  const ToolRun r = run({"--log", kData + "intel.gfs.log", "--relations", kData + "intel.relations",
                         "--particles", "4", "--max-scans", "10", "--out", (dir_ / "out").string(),
                         "--json", json.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: none of the 2984 relations"), std::string::npos) << r.err;
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("{\"relations_used\": 0,"), std::string::npos) << text;
}

}  // namespace
}  // namespace vantage::slam
