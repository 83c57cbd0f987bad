// vantage eval's reading of summary.json, results.csv, table.md and the plots, on summaries
// written here in the format of `vantage explore`.

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <vantage/eval/mission.hpp>
#include <vantage/eval/plots.hpp>
#include <vantage/eval/results_table.hpp>

namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace vantage::eval;

// A summary.json as vantage explore writes it (see apps/vantage/mission_report.cpp).
std::string summary_json(const MissionKey& k, int panoramas, int found, int strict, double path_m,
                         const std::string& extra = "") {
  std::string captures;
  for (int i = 0; i < panoramas; ++i) {
    captures +=
        fmt::format("{}\n    {{\"id\": {}, \"x\": {}, \"y\": 0.5, \"yaw\": 0, \"time_s\": {}}}",
                    i ? "," : "", i + 1, i, 30 + 60 * i);
  }
  std::string objects;
  for (int i = 0; i < 5; ++i) {
    const bool hit = i < found;
    objects += fmt::format(
        "{}\n    {{\"id\": \"obj{}\", \"class\": \"chair\", \"found\": {}, \"fused_id\": {}, "
        "\"iou\": {}, \"panoramas\": [{}]}}",
        i ? "," : "", i, hit ? "true" : "false", hit ? std::to_string(i) : "null",
        hit ? "0.3" : "null", hit ? std::to_string(std::min(i + 1, panoramas)) : "");
  }
  return fmt::format(
      R"({{
  "world": "{}",
  "trial": {},
  "planner": "{}",
  "bins": {},
  "seed": {},
  "detector": "sim",
  "panoramas": {},
  "path_length_m": {},
  "explored_area_m2": 200.5,
  "sim_time_s": 900.2,
  "wall_time_s": 300,
  "stop_reason": "time_budget",
  "stop_detail": "spent 900 s, of a budget of 900 s",
  "collisions": 0,
  "captures": [{}
  ],
  "objects_in_world": 5,
  "objects_detected": {},
  "matching": "same class and 3D IoU >= 0.25, or the centre within 0.25 m of the ground-truth box",
  "false_objects": 1,
  "precision": 0.75,
  "recall": {},
  "objects_detected_iou": {},
  "precision_iou": 0.5,
  "recall_iou": 0.2,{}
  "objects": [{}
  ]
}}
)",
      k.world, k.trial, k.planner, k.bins, k.seed, panoramas, path_m, captures, found, found / 5.0,
      strict, extra, objects);
}

MissionResult mission(const MissionKey& k, int panoramas, int found, int strict, double path_m,
                      const std::string& extra = "") {
  MissionResult m;
  m.key = k;
  m.name = run_name(k);
  m.log = "/tmp/eval/runs/" + m.name + "/log.txt";
  auto s = parse_summary(summary_json(k, panoramas, found, strict, path_m, extra));
  EXPECT_TRUE(s.has_value()) << (s ? "" : s.error().message);
  if (s) {
    m.summary = *s;
    m.ok = true;
  }
  return m;
}

MissionResult failed(const MissionKey& k) {
  MissionResult m;
  m.key = k;
  m.name = run_name(k);
  m.log = "/tmp/eval/runs/" + m.name + "/log.txt";
  m.failure = "exit code 1: slam: unknown parameter 'x', \"quoted\"";
  return m;
}

// RFC 4180 rows (quoted fields with doubled quotes and line breaks).
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1);
  std::string field;
  bool quoted = false, row_started = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    row_started = true;
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(field);
      field.clear();
    } else if (c == '\n') {
      rows.back().push_back(field);
      field.clear();
      rows.emplace_back();
      row_started = false;
    } else {
      field += c;
    }
  }
  if (row_started) rows.back().push_back(field);
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(RunNameTest, NamesEverySettingAndKeepsPathsOut) {
  EXPECT_EQ(run_name({"perch_office", 2, "csqmi", 8, 3}), "perch_office_csqmi_t2_b8_s3");
  EXPECT_EQ(run_name({"/data/worlds/my world/", 1, "frontier", 1, 1}),
            "my_world_frontier_t1_b1_s1");
}

TEST(ParseSummaryTest, KeepsEveryScalarInFileOrder) {
  auto s = parse_summary(summary_json({"perch_office", 1, "csqmi", 8, 1}, 3, 2, 1, 12.5,
                                      "\n  \"new_figure\": 7,\n  \"label\": \"x\",\n  "
                                      "\"missing\": null,"));
  ASSERT_TRUE(s.has_value()) << s.error().message;
  ASSERT_GE(s->scalars.size(), 20u);
  EXPECT_EQ(s->scalars[0].key, "world");
  EXPECT_EQ(s->scalars[0].text, "perch_office");
  EXPECT_FALSE(s->scalars[0].number);
  EXPECT_EQ(s->number("panoramas"), 3.0);
  EXPECT_EQ(s->number("path_length_m"), 12.5);
  EXPECT_EQ(s->number("new_figure"), 7.0);
  EXPECT_EQ(s->text("label"), "x");
  ASSERT_NE(s->find("missing"), nullptr);
  EXPECT_TRUE(s->find("missing")->null);
  EXPECT_EQ(s->find("captures"), nullptr);  // arrays are not scalars
  EXPECT_FALSE(s->number("stop_reason").has_value());
  ASSERT_EQ(s->captures.size(), 3u);
  EXPECT_EQ(s->captures[2].id, 3);
  EXPECT_EQ(s->captures[2].time_s, 150.0);
  ASSERT_EQ(s->objects.size(), 5u);
  EXPECT_TRUE(s->objects[1].found);
  EXPECT_EQ(s->objects[1].iou, 0.3);
  EXPECT_THAT(s->objects[1].panoramas, ElementsAre(2));
  EXPECT_FALSE(s->objects[4].found);
  EXPECT_FALSE(s->objects[4].iou.has_value());
  EXPECT_TRUE(s->timeline.empty());
}

TEST(ParseSummaryTest, ReadsATimelineWhenThereIsOne) {
  auto s = parse_summary(R"({"sim_time_s": 20, "timeline": [
      {"time_s": 10, "explored_area_m2": 40.5, "objects_detected": 1},
      {"time_s": 0, "explored_area_m2": 3}]})");
  ASSERT_TRUE(s.has_value());
  ASSERT_EQ(s->timeline.at("explored_area_m2").size(), 2u);
  EXPECT_EQ(s->timeline.at("explored_area_m2")[0].time_s, 0.0);
  EXPECT_EQ(s->timeline.at("explored_area_m2")[1].value, 40.5);
  EXPECT_EQ(s->timeline.at("objects_detected").size(), 1u);
}

TEST(FiguresAtTest, TakeTheLastSampleAtOrBeforeTheTime) {
  auto s = parse_summary(R"({"sim_time_s": 1200, "timeline": [
      {"time_s": 10, "objects_detected": 0, "panoramas": 1},
      {"time_s": 600, "objects_detected": 2, "panoramas": 9},
      {"time_s": 900, "objects_detected": 3, "panoramas": 12},
      {"time_s": 1100, "objects_detected": 5, "panoramas": 20}]})");
  ASSERT_TRUE(s.has_value());
  add_figures_at(*s, 900.0);
  EXPECT_EQ(s->number("objects_detected_at_900s"), 3.0);
  EXPECT_EQ(s->number("panoramas_at_900s"), 12.0);
  // The timeline has no strict count: no figure for it.
  EXPECT_FALSE(s->find("objects_detected_iou_at_900s"));
  add_figures_at(*s, 5.0);
  EXPECT_EQ(s->number("objects_detected_at_5s"), 0.0);
  // Past the mission's end: its last figures. Adding again replaces the value.
  add_figures_at(*s, 3000.0);
  add_figures_at(*s, 3000.0);
  EXPECT_EQ(s->number("objects_detected_at_3000s"), 5.0);
  std::size_t count = 0;
  for (const auto& f : s->scalars) count += f.key == "panoramas_at_3000s" ? 1 : 0;
  EXPECT_EQ(count, 1u);
}

TEST(ParseSummaryTest, MalformedTextIsAParseError) {
  EXPECT_EQ(parse_summary("{\"panoramas\": [1, 2").error().code, EvalError::kParse);
  EXPECT_EQ(parse_summary("[1, 2]").error().code, EvalError::kParse);
}

TEST(TimeSeriesTest, ObjectsCountFromTheFirstPanoramaThatSawThem) {
  auto s = parse_summary(summary_json({"perch_office", 1, "csqmi", 8, 1}, 3, 3, 1, 10));
  ASSERT_TRUE(s.has_value());
  // Objects 0, 1, 2 were seen first by captures 1, 2, 3 (ending at 30, 90, 150 s).
  const auto found = objects_found_over_time(*s);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].time_s, 30.0);
  EXPECT_EQ(found[2].time_s, 150.0);
  EXPECT_EQ(found[2].value, 3.0);
  const auto panoramas = panoramas_over_time(*s);
  ASSERT_EQ(panoramas.size(), 3u);
  EXPECT_EQ(panoramas[1].time_s, 90.0);
  EXPECT_EQ(panoramas[1].value, 2.0);
}

TEST(CsvFieldTest, QuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(csv_field("time_budget"), "time_budget");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field(" padded"), "\" padded\"");
  EXPECT_EQ(csv_field(""), "");
}

TEST(ResultsCsvTest, HasARowPerMissionWithEveryScalarAndTheDerivedColumns) {
  const std::vector<MissionResult> missions = {
      mission({"perch_office", 1, "csqmi", 8, 1}, 8, 3, 2, 60.0),
      mission({"perch_office", 1, "frontier", 8, 1}, 5, 2, 1, 40.0, "\n  \"added_later\": 1.5,"),
      failed({"perch_office", 2, "csqmi", 8, 1})};
  const auto rows = parse_csv(results_csv(missions));
  ASSERT_EQ(rows.size(), 4u);
  const auto& header = rows[0];
  EXPECT_EQ(header[0], "name");
  EXPECT_EQ(header[1], "status");
  for (const char* key : {"world",
                          "trial",
                          "planner",
                          "bins",
                          "seed",
                          "detector",
                          "panoramas",
                          "path_length_m",
                          "explored_area_m2",
                          "sim_time_s",
                          "wall_time_s",
                          "stop_reason",
                          "stop_detail",
                          "collisions",
                          "objects_in_world",
                          "objects_detected",
                          "matching",
                          "false_objects",
                          "precision",
                          "recall",
                          "objects_detected_iou",
                          "precision_iou",
                          "recall_iou",
                          "added_later",
                          "detections_per_m",
                          "failure",
                          "log"}) {
    column(header, key);
  }
  for (const auto& row : rows) EXPECT_EQ(row.size(), header.size());
  EXPECT_EQ(rows[1][column(header, "status")], "ok");
  EXPECT_EQ(rows[1][column(header, "panoramas")], "8");
  EXPECT_EQ(rows[1][column(header, "matching")],
            "same class and 3D IoU >= 0.25, or the centre within 0.25 m of the ground-truth box");
  EXPECT_DOUBLE_EQ(std::stod(rows[1][column(header, "detections_per_m")]), 0.05);
  EXPECT_EQ(rows[1][column(header, "added_later")], "");
  EXPECT_EQ(rows[2][column(header, "added_later")], "1.5");
  // The failed mission: its settings, its failure and its log.
  EXPECT_EQ(rows[3][column(header, "status")], "failed");
  EXPECT_EQ(rows[3][column(header, "trial")], "2");
  EXPECT_EQ(rows[3][column(header, "planner")], "csqmi");
  EXPECT_EQ(rows[3][column(header, "panoramas")], "");
  EXPECT_EQ(rows[3][column(header, "failure")], failed({"perch_office", 2, "csqmi", 8, 1}).failure);
  EXPECT_THAT(rows[3][column(header, "log")], HasSubstr("perch_office_csqmi_t2_b8_s1/log.txt"));
}

std::vector<MissionResult> grid() {
  // csqmi finds 3, 4, 3, 5 objects with seeds 1..4 of trial 1, frontier 2, 2, 3, 3; seed 4 of
  // frontier failed, so three pairs.
  std::vector<MissionResult> m;
  const int csqmi[] = {3, 4, 3, 5}, frontier[] = {2, 2, 3, 3};
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    m.push_back(mission({"perch_office", 1, "csqmi", 8, seed}, 8, csqmi[seed - 1], 1, 50.0));
    if (seed < 4) {
      m.push_back(mission({"perch_office", 1, "frontier", 8, seed}, 5, frontier[seed - 1], 1, 30));
    } else {
      m.push_back(failed({"perch_office", 1, "frontier", 8, seed}));
    }
    m.push_back(mission({"perch_office", 2, "csqmi", 8, seed}, 9, 2, 2, 50.0));
    m.push_back(mission({"perch_office", 2, "frontier", 8, seed}, 6, 2, 1, 30));
  }
  return m;
}

TEST(PlannerPairsTest, CsqmiAgainstFrontierComesFirst) {
  const std::vector<std::string> planners = {"nbv_lines", "frontier", "csqmi"};
  const auto pairs = planner_pairs(planners);
  ASSERT_EQ(pairs.size(), 3u);
  using Pair = std::pair<std::string, std::string>;
  EXPECT_EQ(pairs[0], Pair("csqmi", "frontier"));
  EXPECT_EQ(pairs[1], Pair("nbv_lines", "frontier"));
  EXPECT_EQ(pairs[2], Pair("nbv_lines", "csqmi"));
  EXPECT_TRUE(planner_pairs(std::vector<std::string>{"csqmi"}).empty());
}

TEST(ComparePlannersTest, PairsFinishedMissionsBySeedPerTrialAndOverAll) {
  const auto missions = grid();
  const auto c = compare_planners(missions, "csqmi", "frontier", "objects_detected");
  ASSERT_EQ(c.size(), 3u);  // trial 1, trial 2, all
  EXPECT_EQ(c[0].trial, 1);
  EXPECT_THAT(c[0].a_values, ElementsAre(3, 4, 3));
  EXPECT_THAT(c[0].b_values, ElementsAre(2, 2, 3));
  EXPECT_NEAR(c[0].t.mean_difference, 1.0, 1e-12);
  EXPECT_EQ(c[1].trial, 2);
  EXPECT_EQ(c[1].t.n, 4u);
  EXPECT_EQ(c[1].wilcoxon.n, 0u);  // every difference zero
  EXPECT_EQ(c[1].wilcoxon.p, 1.0);
  EXPECT_FALSE(c[2].trial.has_value());
  EXPECT_EQ(c[2].t.n, 7u);
  const auto strict = compare_planners(missions, "csqmi", "frontier", "objects_detected_iou");
  EXPECT_THAT(strict[1].a_values, ElementsAre(2, 2, 2, 2));
}

TEST(TableMarkdownTest, PutsThePaperBesideOursAndComparesThePlanners) {
  const auto missions = grid();
  TableContext context;
  context.command = "vantage eval --seeds 4";
  context.plots = {"plots/perch_office_objects_by_trial.png"};
  const std::string md = table_markdown(missions, context);
  EXPECT_THAT(md, HasSubstr("16 missions: 15 finished, 1 failed."));
  EXPECT_THAT(md, HasSubstr("vantage eval --seeds 4"));
  EXPECT_THAT(md, HasSubstr("CSQMI 8, 9, 8, 8; frontier 5, 6, 6, 6"));
  EXPECT_THAT(md, HasSubstr("Fig. 3"));
  // Trial 1 of the paper's CSQMI row: 8 panoramas there, 8.0 here over 4 seeds.
  EXPECT_THAT(md, HasSubstr("| 1 | CSQMI / csqmi | 8 | 8.0 [8.0, 8.0] | in Fig. 3 only | 3.75 ["));
  EXPECT_THAT(md, HasSubstr("| 1 | teleoperation / teleop | no panoramas | not run |"));
  EXPECT_THAT(md, HasSubstr("| perch_office | all | csqmi | 8 |"));
  EXPECT_THAT(md, HasSubstr("time_budget 4"));
  EXPECT_THAT(md, HasSubstr("### csqmi vs frontier"));
  EXPECT_THAT(md, HasSubstr("| perch_office | 8 | 1 | lenient, at the end | 3 | 1.00 ["));
  EXPECT_THAT(md, HasSubstr("(no non-zero difference)"));
  EXPECT_THAT(md, HasSubstr("## Failed missions"));
  EXPECT_THAT(md, HasSubstr("perch_office_frontier_t1_b8_s4: exit code 1"));
  EXPECT_THAT(md, HasSubstr("![plots/perch_office_objects_by_trial.png]"));
  EXPECT_THAT(md, Not(HasSubstr("nan")));
}

TEST(TableMarkdownTest, SaysSoWhenThePaperWorldWasNotRun) {
  const std::vector<MissionResult> missions = {mission({"aces", 1, "csqmi", 8, 1}, 4, 1, 0, 80)};
  const std::string md = table_markdown(missions, {});
  EXPECT_THAT(md, HasSubstr("ran no mission on perch_office"));
  EXPECT_THAT(md, HasSubstr("One planner only"));
}

TEST(FormatTest, MeansIntervalsAndPValues) {
  EXPECT_EQ(format_mean_interval(mean_interval(std::vector<double>{1, 2, 3}), 1),
            "2.0 [-0.5, 4.5]");
  EXPECT_EQ(format_mean_interval(mean_interval(std::vector<double>{4}), 2), "4.00");
  EXPECT_EQ(format_mean_interval(mean_interval(std::vector<double>{}), 2), "n/a");
  EXPECT_EQ(format_p(0.0028329), "0.00283");
  EXPECT_EQ(format_p(1e-9), "< 1e-6");
  EXPECT_EQ(format_p(std::nan("")), "n/a");
}

TEST(NiceTicksTest, AreRoundAndCoverTheRange) {
  EXPECT_THAT(nice_ticks(0, 5), ElementsAre(0, 1, 2, 3, 4, 5));
  EXPECT_THAT(nice_ticks(0, 9.3), ElementsAre(0, 2, 4, 6, 8, 10));
  EXPECT_THAT(nice_ticks(0, 870), ElementsAre(0, 200, 400, 600, 800, 1000));
  const auto small = nice_ticks(0.12, 0.58);
  EXPECT_NEAR(small.front(), 0.1, 1e-12);
  EXPECT_NEAR(small.back(), 0.6, 1e-12);
  EXPECT_GE(nice_ticks(3, 3).size(), 2u);  // a flat range still gets an axis
}

// Pixels of the image that are not white.
int inked(const cv::Mat& image) {
  int n = 0;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const auto p = image.at<cv::Vec3b>(r, c);
      n += (p[0] < 250 || p[1] < 250 || p[2] < 250) ? 1 : 0;
    }
  }
  return n;
}

TEST(PlotsTest, BarsAreDrawnInTheirSeriesColour) {
  Figure f;
  f.title = "bars";
  f.categories = {"trial 1", "trial 2"};
  Series s;
  s.name = "csqmi";
  s.kind = SeriesKind::kBars;
  s.x = {0, 1};
  s.y = {4, 2};
  s.low = {3, 1};
  s.high = {5, 3};
  f.series.push_back(s);
  const cv::Mat image = render(f, 800, 500);
  ASSERT_EQ(image.cols, 800);
  ASSERT_EQ(image.rows, 500);
  // The bar of trial 1 fills the middle of the left half of the plot area with colour 0.
  const cv::Scalar colour = palette(0);
  int coloured = 0;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const auto p = image.at<cv::Vec3b>(r, c);
      coloured += (p[0] == colour[0] && p[1] == colour[1] && p[2] == colour[2]) ? 1 : 0;
    }
  }
  EXPECT_GT(coloured, 5000);
}

TEST(PlotsTest, EvaluationFiguresCoverEveryPlotAndAreWritten) {
  const auto missions = grid();
  const auto figures = evaluation_figures(missions, "perch_office");
  std::vector<std::string> stems;
  for (const auto& f : figures) stems.push_back(f.stem);
  EXPECT_THAT(stems, ElementsAre("perch_office_objects_by_trial", "perch_office_panoramas_by_trial",
                                 "perch_office_objects_vs_distance", "perch_office_objects_vs_time",
                                 "perch_office_panoramas_vs_time", "perch_office_area_vs_time"));
  // The panoramas carry the paper's Table I as markers for csqmi and frontier.
  int markers = 0;
  for (const auto& s : figures[1].figure.series) markers += s.kind == SeriesKind::kMarkers;
  EXPECT_EQ(markers, 2);
  // No timeline in these summaries: the area plot says so.
  EXPECT_THAT(figures[5].figure.note, HasSubstr("no explored area over time"));

  const auto folder =
      std::filesystem::temp_directory_path() / ("vantage_eval_plots_" + std::to_string(::getpid()));
  std::filesystem::remove_all(folder);
  auto written = write_plots(missions, folder);
  ASSERT_TRUE(written.has_value()) << written.error().message;
  ASSERT_EQ(written->size(), 6u);
  for (const auto& file : *written) {
    const cv::Mat image = cv::imread(file.string());
    ASSERT_FALSE(image.empty()) << file;
    EXPECT_GT(inked(image), 2000) << file;
  }
  std::filesystem::remove_all(folder);
}

TEST(PlotsTest, TimelinesGiveTheCurvesOfAreaAndObjectsWhenEveryMissionHasOne) {
  const std::string timeline =
      "\n  \"timeline\": [{\"time_s\": 0, \"explored_area_m2\": 20, \"objects_detected\": 0}, "
      "{\"time_s\": 400, \"explored_area_m2\": 150, \"objects_detected\": 2}],";
  const std::vector<MissionResult> missions = {
      mission({"aces", 1, "csqmi", 8, 1}, 4, 3, 1, 80, timeline),
      mission({"aces", 1, "frontier", 8, 1}, 3, 2, 1, 60, timeline)};
  const auto figures = evaluation_figures(missions, "aces");
  ASSERT_EQ(figures.size(), 6u);
  const Figure& found = figures[3].figure;
  const Figure& area = figures[5].figure;
  EXPECT_THAT(area.note, Not(HasSubstr("no explored area")));
  EXPECT_THAT(found.note, Not(HasSubstr("first panorama")));
  // A faint curve per mission and a mean per planner.
  ASSERT_EQ(area.series.size(), 4u);
  EXPECT_EQ(area.series[0].kind, SeriesKind::kLine);
  EXPECT_THAT(area.series[0].y, ElementsAre(20, 150, 150));  // held to the mission's end
  EXPECT_EQ(found.series[0].y.back(), 2.0);
  // One mission without a timeline: back to what the summaries have.
  std::vector<MissionResult> mixed = missions;
  mixed.push_back(mission({"aces", 1, "csqmi", 8, 2}, 4, 3, 1, 80));
  EXPECT_THAT(evaluation_figures(mixed, "aces")[5].figure.note, HasSubstr("no explored area"));
}

}  // namespace
