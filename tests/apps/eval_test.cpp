// vantage eval end to end: the real tool running real missions as child processes.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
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
  return vantage::test::fresh_folder("vantage_eval_" + name);
}

std::string read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

bool is_png(const std::filesystem::path& path) {
  return read(path).starts_with("\x89PNG\r\n\x1a\n");
}

TEST(EvalCommandTest, TinyGridWritesResultsTableAndPlotsAndResumes) {
  const auto out = fresh_folder("tiny");
  const std::string command =
      "eval --worlds perch_office --planners csqmi,frontier --trials 1 --seeds 1 --budget-s 60 "
      "--jobs 2 --out " +
      out.string();
  const auto start = std::chrono::steady_clock::now();
  const ToolRun run = vantage(command);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(run.exit_code, 0) << run.output;
  RecordProperty("wall_time_s", std::to_string(seconds));
  EXPECT_THAT(run.output, HasSubstr("2 missions, 2 to run"));
  EXPECT_THAT(run.output, HasSubstr("ok perch_office_csqmi_t1_b4_s1"));  // plain lines: a pipe
  EXPECT_THAT(run.output, HasSubstr("csqmi - frontier objects found"));

  const auto csv = lines(read(out / "results.csv"));
  ASSERT_EQ(csv.size(), 3u) << read(out / "results.csv");
  EXPECT_TRUE(csv[0].starts_with("name,status,world,trial,planner,bins,seed,detector,panoramas"));
  EXPECT_THAT(csv[0], HasSubstr(",objects_detected_iou,"));
  EXPECT_THAT(csv[0], HasSubstr(",detections_per_m,failure,log"));
  EXPECT_TRUE(csv[1].starts_with("perch_office_csqmi_t1_b4_s1,ok,perch_office,1,csqmi,4,1,"));
  EXPECT_TRUE(csv[2].starts_with("perch_office_frontier_t1_b4_s1,ok,perch_office,1,frontier,4,1,"));

  const std::string table = read(out / "table.md");
  EXPECT_THAT(table, HasSubstr("2 missions: 2 finished, 0 failed."));
  EXPECT_THAT(table, HasSubstr("CSQMI 8, 9, 8, 8; frontier 5, 6, 6, 6"));
  EXPECT_THAT(table, HasSubstr("| 1 | CSQMI / csqmi | 8 |"));
  EXPECT_THAT(table, HasSubstr("### csqmi vs frontier"));
  EXPECT_THAT(table, HasSubstr("| perch_office | 4 | 1 | lenient, at the end | 1 |"));
  // The default comparison time, beyond this 60 s budget: the missions' last figures.
  EXPECT_THAT(csv[0], HasSubstr(",objects_detected_at_900s,objects_detected_iou_at_900s,"));
  EXPECT_THAT(table, HasSubstr("| perch_office | 4 | 1 | strict, at 900 s | 1 |"));
  EXPECT_THAT(table, HasSubstr("| found at 900 s (lenient) |"));

  for (const char* plot : {"objects_by_trial", "panoramas_by_trial", "objects_vs_distance",
                           "objects_vs_time", "panoramas_vs_time", "area_vs_time"}) {
    const auto file = out / "plots" / (std::string("perch_office_") + plot + ".png");
    EXPECT_TRUE(is_png(file)) << file;
  }
  for (const char* name : {"perch_office_csqmi_t1_b4_s1", "perch_office_frontier_t1_b4_s1"}) {
    const auto folder = out / "runs" / name;
    EXPECT_TRUE(std::filesystem::exists(folder / "log.txt")) << name;
    const YAML::Node s = YAML::LoadFile((folder / "summary.json").string());
    EXPECT_EQ(s["stop_reason"].as<std::string>(), "time_budget") << name;
  }

  // The same command again takes both missions from the first run.
  const ToolRun again = vantage(command);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("2 missions, 0 to run (2 from an earlier eval)"));
  EXPECT_EQ(lines(read(out / "results.csv")).size(), 3u);
  std::filesystem::remove_all(out);
}

TEST(EvalCommandTest, FailedMissionIsReportedWithItsLogAndTheEvalGoesOn) {
  const auto out = fresh_folder("failed");
  const ToolRun run = vantage(
      "eval --planners frontier --trials 1,2 --seeds 1 --jobs 2 "
      "-p slam.no_such_parameter:=1 --out " +
      out.string());
  EXPECT_EQ(run.exit_code, 1) << run.output;
  const std::string log = (out / "runs" / "perch_office_frontier_t1_b4_s1" / "log.txt").string();
  EXPECT_THAT(run.output, HasSubstr("FAILED perch_office_frontier_t1_b4_s1"));
  EXPECT_THAT(run.output, HasSubstr("log: " + log));
  EXPECT_THAT(run.output, HasSubstr("FAILED perch_office_frontier_t2_b4_s1"));
  EXPECT_THAT(read(log), HasSubstr("no_such_parameter"));
  const auto csv = lines(read(out / "results.csv"));
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_TRUE(csv[1].starts_with("perch_office_frontier_t1_b4_s1,failed,perch_office,1,frontier"));
  EXPECT_THAT(read(out / "table.md"), HasSubstr("## Failed missions"));
  std::filesystem::remove_all(out);
}

TEST(EvalCommandTest, BadInputIsAUsageErrorNamingTheFlagAndTheValue) {
  const auto expect_usage = [](const std::string& arguments, const std::string& flag,
                               const std::string& value) {
    const ToolRun run = vantage("eval " + arguments + " --out " + fresh_folder("bad").string());
    EXPECT_EQ(run.exit_code, 2) << arguments << ": " << run.output;
    EXPECT_THAT(run.output, HasSubstr(flag)) << arguments;
    EXPECT_THAT(run.output, HasSubstr(value)) << arguments;
  };
  expect_usage("--planners csqmi,nearest_cheese", "--planners", "nearest_cheese");
  expect_usage("--worlds atlantis", "--worlds", "atlantis");
  expect_usage("--trials 1,,2", "--trials", "1,,2");
  expect_usage("--trials 9", "--trials 9", "4 placement");
  expect_usage("--bins 8,x", "--bins", "8,x");
  expect_usage("--seeds 0", "--seeds", "'0'");
  expect_usage("--jobs 0", "--jobs", "'0'");
  expect_usage("--budget-s -1", "--budget-s", "-1");
  expect_usage("--compare-at -5", "--compare-at", "-5");
  expect_usage("-p slam", "-p", "slam");
}

}  // namespace
