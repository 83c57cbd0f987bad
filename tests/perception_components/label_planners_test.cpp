// The object-map goal selectors nbv_labels and nbv_combined behind the planner's goal-selection
// interface, on hand-made maps with analytic gains.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/base/options.hpp>
#include <vantage/perception/label_planners.hpp>
#include <vantage/planner/planners.hpp>

namespace vantage::perception {
namespace {

using planner::Candidate;
using planner::CandidateStatus;
using planner::GoalDecision;
using planner::PlanningRequest;
using planner::SelectionOutcome;

constexpr double kPi = std::numbers::pi;

grid::GridGeometry geometry(double size_x, double size_y, double resolution = 0.1) {
  grid::GridGeometry g;
  g.origin = {0.0, 0.0};
  g.resolution = resolution;
  g.width = static_cast<int>(std::lround(size_x / resolution));
  g.height = static_cast<int>(std::lround(size_y / resolution));
  return g;
}

// A free room of size_x x size_y metres with walls of one cell along its border.
grid::OccupancyGrid room(double size_x, double size_y) {
  grid::OccupancyGrid map(geometry(size_x, size_y), grid::kFree);
  const grid::GridGeometry& g = map.geometry;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (x == 0 || y == 0 || x == g.width - 1 || y == g.height - 1) {
        map.cells[g.linear({x, y})] = grid::kOccupied;
      }
    }
  }
  return map;
}

// A label-uncertainty grid (percent) of `g`: `inside` in the axis-aligned rectangle
// [x0, x1] x [y0, y1] (cell centres), `outside` elsewhere.
grid::OccupancyGrid uncertainty_patch(const grid::GridGeometry& g, double x0, double y0, double x1,
                                      double y1, std::int8_t inside, std::int8_t outside) {
  grid::OccupancyGrid out(g, outside);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const Eigen::Vector2d c = g.center({x, y});
      if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) {
        out.cells[g.linear({x, y})] = inside;
      }
    }
  }
  return out;
}

PlanningRequest request(const grid::OccupancyGrid& map, const Pose2& robot,
                        const grid::OccupancyGrid* labels) {
  PlanningRequest r;
  r.map = &map;
  r.robot = robot;
  r.label_uncertainty = labels;
  return r;
}

planner::SampledViewOptions sampling(int samples = 200) {
  planner::SampledViewOptions s;
  s.samples = samples;
  s.seed = 7;
  return s;
}

GoalDecision select(planner::GoalSelector& selector, const PlanningRequest& r) {
  auto d = selector.select(r);
  EXPECT_TRUE(d) << (d ? "" : d.error().message);
  return d ? std::move(*d) : GoalDecision{};
}

// An annulus of [0.8, 3.5] m seen all round: pi (3.5^2 - 0.8^2) m^2.
const double kFullView = kPi * (3.5 * 3.5 - 0.8 * 0.8);

TEST(LabelPlannerTest, WithoutALabelMapEverythingIsUnseenAndAnOpenViewSeesTheWholeAnnulus) {
  const grid::OccupancyGrid map = room(20.0, 20.0);
  auto selector = make_nbv_labels(sampling(), {});
  ASSERT_TRUE(selector) << selector.error().message;
  const GoalDecision d = select(**selector, request(map, {10.0, 10.0, 0.0}, nullptr));
  ASSERT_EQ(d.outcome, SelectionOutcome::kGoal) << d.reason;
  EXPECT_EQ(d.planner, "nbv_labels");
  // Candidates 3.5 m or more from the walls see the whole annulus; nearer ones less.
  int open = 0;
  for (const Candidate& c : d.candidates) {
    EXPECT_LE(c.gain, kFullView * 1.01);
    const double wall =
        std::min({c.position.x(), c.position.y(), 20.0 - c.position.x(), 20.0 - c.position.y()});
    if (wall > 3.7) {
      EXPECT_NEAR(c.gain, kFullView, 0.02 * kFullView) << c.position.transpose();
      ++open;
    } else if (wall < 2.0) {
      EXPECT_LT(c.gain, 0.95 * kFullView) << c.position.transpose();
    }
  }
  EXPECT_GT(open, 10);
}

TEST(LabelPlannerTest, GoesWhereTheLabelsAreUncertainAndSeesTheWholePatch) {
  const grid::OccupancyGrid map = room(20.0, 20.0);
  // Everything seen and certain except a 2 m x 2 m patch of full uncertainty around (15, 10).
  const grid::OccupancyGrid labels = uncertainty_patch(map.geometry, 14.0, 9.0, 16.0, 11.0, 100, 0);
  const double patch = 2.0 * 2.0;
  auto selector = make_nbv_labels(sampling(), {});
  ASSERT_TRUE(selector);
  const GoalDecision d = select(**selector, request(map, {5.0, 10.0, 0.0}, &labels));
  ASSERT_EQ(d.outcome, SelectionOutcome::kGoal) << d.reason;
  ASSERT_TRUE(d.goal.has_value());
  // A view 1.5 .. 2.0 m from the patch centre holds the whole patch in its annulus.
  EXPECT_NEAR(d.goal->gain, patch, 0.1 * patch);
  EXPECT_LT((d.goal->position - Eigen::Vector2d(15.0, 10.0)).norm(), 3.5 + 1.5);
  for (const Candidate& c : d.candidates) {
    EXPECT_LE(c.gain, patch * 1.05);
    // Farther than the range plus the patch's half diagonal: nothing uncertain in view.
    if ((c.position - Eigen::Vector2d(15.0, 10.0)).norm() > 3.5 + 1.5) {
      EXPECT_NEAR(c.gain, 0.0, 1e-9) << c.position.transpose();
    }
  }
}

TEST(LabelPlannerTest, AnUncertaintyGridOfAnotherGeometryIsResampledOntoTheMap) {
  const grid::OccupancyGrid map = room(20.0, 20.0);
  const grid::OccupancyGrid fine = uncertainty_patch(map.geometry, 14.0, 9.0, 16.0, 11.0, 100, 0);
  // The same patch on a 0.5 m grid that covers only part of the map (the rest counts unseen).
  grid::GridGeometry coarse_geometry = geometry(12.0, 10.0, 0.5);
  coarse_geometry.origin = {8.0, 5.0};
  const grid::OccupancyGrid coarse =
      uncertainty_patch(coarse_geometry, 14.0, 9.0, 16.0, 11.0, 100, 0);
  auto gain = LabelUncertaintyGain::create({});
  ASSERT_TRUE(gain);
  ASSERT_TRUE((*gain)->prepare(request(map, {5.0, 10.0, 0.0}, &fine)));
  const double at_fine = (*gain)->gain({13.0, 10.0}, 0.0);
  ASSERT_TRUE((*gain)->prepare(request(map, {5.0, 10.0, 0.0}, &coarse)));
  const double at_coarse = (*gain)->gain({13.0, 10.0}, 0.0);
  EXPECT_NEAR(at_fine, 4.0, 0.4);
  EXPECT_NEAR(at_coarse, at_fine, 0.1 * at_fine);
  // Outside the coarse grid everything is unseen: a view there sees a full annulus.
  EXPECT_NEAR((*gain)->gain({4.0, 10.0}, 0.0), kFullView, 0.02 * kFullView);
}

TEST(LabelPlannerTest, StopsWhenEveryLabelIsCertain) {
  const grid::OccupancyGrid map = room(12.0, 12.0);
  const grid::OccupancyGrid labels(map.geometry, 0);
  auto selector = make_nbv_labels(sampling(), {});
  ASSERT_TRUE(selector);
  const GoalDecision d = select(**selector, request(map, {6.0, 6.0, 0.0}, &labels));
  EXPECT_EQ(d.outcome, SelectionOutcome::kInformationExhausted) << d.reason;
  EXPECT_FALSE(d.goal.has_value());
  EXPECT_FALSE(d.candidates.empty());
}

// A map explored up to x = 10 m (free with walls at the bottom, the top and on the left), unknown
// beyond: the assumed line between the walls' open ends is what nbv_lines wants to look at.
grid::OccupancyGrid half_explored() {
  grid::OccupancyGrid map(geometry(20.0, 10.0), grid::kUnknown);
  const grid::GridGeometry& g = map.geometry;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < 100; ++x) {
      const bool wall = x == 0 || y == 0 || y == g.height - 1;
      map.cells[g.linear({x, y})] = wall ? grid::kOccupied : grid::kFree;
    }
  }
  return map;
}

planner::NbvLinesOptions lines_options() {
  planner::NbvLinesOptions o;
  o.sampling = sampling(150);
  o.sampling.min_gain = 0.0;
  return o;
}

std::map<int, double> gain_by_sample(const GoalDecision& d) {
  std::map<int, double> out;
  for (const Candidate& c : d.candidates) out[c.group] = c.gain;
  return out;
}

TEST(LabelPlannerTest, CombinedGainIsTheWeightedSumOfTheNormalisedGainsOnTheSameSamples) {
  const grid::OccupancyGrid map = half_explored();
  // Labels uncertain around (3, 5), far from the gap at x = 10.
  const grid::OccupancyGrid labels = uncertainty_patch(map.geometry, 2.0, 4.0, 4.0, 6.0, 100, 0);
  const PlanningRequest r = request(map, {6.0, 5.0, 0.0}, &labels);
  const planner::NbvLinesOptions lines = lines_options();

  LabelPlannerOptions label_options;
  label_options.labels_min_gain = 0.0;
  auto labels_selector = make_nbv_labels(lines.sampling, label_options);
  auto lines_selector = planner::make_nbv_lines(lines);
  ASSERT_TRUE(labels_selector && lines_selector);
  const auto by_labels = gain_by_sample(select(**labels_selector, r));
  const auto by_lines = gain_by_sample(select(**lines_selector, r));
  ASSERT_FALSE(by_labels.empty());
  double max_l = 0.0, max_n = 0.0;
  for (const auto& [sample, g] : by_labels) max_l = std::max(max_l, g);
  for (const auto& [sample, g] : by_lines) max_n = std::max(max_n, g);
  ASSERT_GT(max_l, 0.0);
  ASSERT_GT(max_n, 0.0) << "the gap at x = 10 m is visible from some samples";

  LabelPlannerOptions combined_options;
  combined_options.label_weight = 0.3;
  auto combined = make_nbv_combined(lines, combined_options);
  ASSERT_TRUE(combined) << combined.error().message;
  EXPECT_EQ((*combined)->name(), "nbv_combined");
  const GoalDecision d = select(**combined, r);
  ASSERT_EQ(d.outcome, SelectionOutcome::kGoal) << d.reason;
  EXPECT_EQ(d.planner, "nbv_combined");
  ASSERT_EQ(d.candidates.size(), by_labels.size());
  for (const Candidate& c : d.candidates) {
    ASSERT_TRUE(by_labels.contains(c.group));
    const double n = by_lines.contains(c.group) ? by_lines.at(c.group) : 0.0;
    EXPECT_NEAR(c.gain, 0.3 * by_labels.at(c.group) / max_l + 0.7 * n / max_n, 1e-9);
    EXPECT_GE(c.gain, 0.0);
    EXPECT_LE(c.gain, 1.0 + 1e-12);
  }
  // The goal is the best score: gain traded against travel as nbv_lines trades it.
  for (const Candidate& c : d.candidates) {
    if (c.status == CandidateStatus::kEligible) {
      EXPECT_LE(c.score, d.goal->score + 1e-12);
    }
  }
}

TEST(LabelPlannerTest, CombinedWithAllWeightOnOneTermChoosesWhatThatPlannerChooses) {
  const grid::OccupancyGrid map = half_explored();
  const grid::OccupancyGrid labels = uncertainty_patch(map.geometry, 2.0, 4.0, 4.0, 6.0, 100, 0);
  const PlanningRequest r = request(map, {6.0, 5.0, 0.0}, &labels);
  const planner::NbvLinesOptions lines = lines_options();

  auto labels_alone = make_nbv_labels(lines.sampling, {});
  auto lines_alone = planner::make_nbv_lines(lines);
  ASSERT_TRUE(labels_alone && lines_alone);
  const GoalDecision by_labels = select(**labels_alone, r);
  const GoalDecision by_lines = select(**lines_alone, r);
  ASSERT_TRUE(by_labels.goal && by_lines.goal);
  // The two planners disagree here (the patch and the gap are 7 m apart)...
  EXPECT_GT((by_labels.goal->position - by_lines.goal->position).norm(), 2.0);

  // ...and the combined planner follows the one that has all the weight.
  for (const auto& [weight, expected] :
       {std::pair{1.0, by_labels.goal->position}, std::pair{0.0, by_lines.goal->position}}) {
    LabelPlannerOptions o;
    o.label_weight = weight;
    auto combined = make_nbv_combined(lines, o);
    ASSERT_TRUE(combined);
    const GoalDecision d = select(**combined, r);
    ASSERT_TRUE(d.goal) << d.reason;
    EXPECT_LT((d.goal->position - expected).norm(), 1e-9) << "label_weight " << weight;
  }
}

TEST(LabelPlannerTest, FactoryAndRegistryMakeThemByName) {
  planner::GoalSelectorFactory factory = planner::builtin_goal_selectors();
  add_label_planners(factory);
  const std::vector<std::string> names = factory.names();
  for (const char* name : {"csqmi", "frontier", "nbv_lines", "nbv_labels", "nbv_combined"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  }
  for (const char* name : {"nbv_labels", "nbv_combined"}) {
    auto s = factory.make(name, {});
    ASSERT_TRUE(s) << name << ": " << s.error().message;
    EXPECT_EQ((*s)->name(), name);
  }

  // The library registered both when it was loaded.
  auto plugin = planner::GoalSelectorRegistry::instance().find("nbv_combined");
  ASSERT_TRUE(plugin) << plugin.error().message;
  auto from_registry = plugin->make();
  ASSERT_TRUE(from_registry) << from_registry.error().message;
  EXPECT_EQ((*from_registry)->name(), "nbv_combined");
}

TEST(LabelPlannerTest, ThePlannerIndexBesideTheLibraryListsBoth) {
  std::ifstream index(VANTAGE_BINARY_DIR "/lib/vantage_perception_planning.planners");
  ASSERT_TRUE(index) << "no index beside the library";
  std::vector<std::string> listed;
  for (std::string line; std::getline(index, line);) {
    if (!line.empty()) listed.push_back(line);
  }
  EXPECT_EQ(listed, (std::vector<std::string>{"nbv_labels", "nbv_combined"}));
}

TEST(LabelPlannerTest, PluginDefaultsAreTheSampledViewAndLabelDefaults) {
  planner::GoalSelectorFactory factory;
  add_label_planners(factory);
  auto labels = factory.find("nbv_labels");
  auto combined = factory.find("nbv_combined");
  ASSERT_TRUE(labels && combined);
  const auto l = (*labels)->default_options().as<NbvLabelsOptions>();
  const auto c = (*combined)->default_options().as<NbvCombinedOptions>();
  const planner::SampledViewOptions sampling;
  const LabelPlannerOptions label_options;
  for (const planner::SampledViewOptions& s : {l.sampling, c.lines.sampling}) {
    EXPECT_EQ(s.samples, sampling.samples);
    EXPECT_EQ(s.seed, sampling.seed);
    EXPECT_EQ(s.headings, sampling.headings);
    EXPECT_EQ(s.c1, sampling.c1);
    EXPECT_EQ(s.c2, sampling.c2);
    EXPECT_EQ(s.free_threshold, sampling.free_threshold);
    EXPECT_EQ(s.occupied_threshold, sampling.occupied_threshold);
  }
  for (const LabelPlannerOptions& o : {l.labels, c.labels}) {
    EXPECT_EQ(o.labels_min_gain, label_options.labels_min_gain);
    EXPECT_EQ(o.label_weight, label_options.label_weight);
    EXPECT_EQ(o.combined_min_gain, label_options.combined_min_gain);
    EXPECT_EQ(o.view.max_range, label_options.view.max_range);
  }
  // Each plugin declares the options it uses under their own names.
  const options::OptionSet lo = (*labels)->default_options();
  const options::OptionSet co = (*combined)->default_options();
  for (const char* name : {"samples", "seed", "labels_min_gain", "view.angular_step"}) {
    EXPECT_NE(lo.find(name), nullptr) << name;
  }
  for (const char* name : {"samples", "label_weight", "combined_min_gain", "view.hfov"}) {
    EXPECT_NE(co.find(name), nullptr) << name;
  }
  // Clearance comes from PlannerCommon; a min_gain the plugin replaces is not offered.
  // The view's range is the camera's (PlannerCommon).
  for (const char* name :
       {"clearance", "min_gain", "label_weight", "view.min_range", "view.max_range"}) {
    EXPECT_EQ(lo.find(name), nullptr) << name;
  }
  for (const char* name : {"clearance", "min_gain", "labels_min_gain"}) {
    EXPECT_EQ(co.find(name), nullptr) << name;
  }
}

TEST(LabelPlannerTest, InvalidOptionsAreRejectedWithTheOptionNamed) {
  LabelPlannerOptions weight;
  weight.label_weight = 1.5;
  auto bad = make_nbv_combined(lines_options(), weight);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, planner::PlannerError::kInvalidOptions);
  EXPECT_NE(bad.error().message.find("label_weight"), std::string::npos);

  LabelPlannerOptions range;
  range.view.max_range = 0.5;  // below min_range
  EXPECT_FALSE(make_nbv_labels(sampling(), range));
  planner::GoalSelectorFactory factory;
  add_label_planners(factory);
  auto labels_plugin = factory.find("nbv_labels");
  ASSERT_TRUE(labels_plugin);
  NbvLabelsOptions bad_labels;
  bad_labels.labels = range;
  EXPECT_FALSE(
      (*labels_plugin)->make(options::OptionSet::of(NbvLabelsOptions::schema(), bad_labels)));

  auto combined_plugin = factory.find("nbv_combined");
  ASSERT_TRUE(combined_plugin);
  NbvCombinedOptions bad_combined;
  bad_combined.labels = weight;
  auto made =
      (*combined_plugin)->make(options::OptionSet::of(NbvCombinedOptions::schema(), bad_combined));
  ASSERT_FALSE(made);
  EXPECT_EQ(made.error().code, planner::PlannerError::kInvalidOptions);

  // Set as a parameter, the value is refused with the option named.
  options::OptionSet set = (*combined_plugin)->default_options();
  ASSERT_NE(set.find("label_weight"), nullptr);
  const options::Field field = *set.find("label_weight");
  const auto refused = set.set(field, 1.5);
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->find("label_weight"), std::string::npos) << *refused;
}

}  // namespace
}  // namespace vantage::perception
