#include <cmath>

#include <gtest/gtest.h>

#include <vantage/planner/planners.hpp>
#include <vantage/planner/validation.hpp>

#include "test_worlds.hpp"

namespace vantage::planner {
namespace {

using testing::AngleMapper;
using testing::two_rooms;

// The west room mapped by two panoramas; the east room unseen except through the door.
struct WestMapped {
  grid::OccupancyGrid world = two_rooms();
  AngleMapper mapper{world.geometry};
  grid::OccupancyGrid map;
  std::vector<Eigen::Vector2d> captures = {{1.5, 3.0}, {3.5, 3.0}};
  WestMapped() {
    for (const auto& c : captures) mapper.insert_panorama(world, c);
    map = mapper.flatten();
  }
  PlanningRequest request(Pose2 robot = {3.5, 3.0, 0.0}) const {
    PlanningRequest r;
    r.map = &map;
    r.angle_grid = &mapper.grid;
    r.robot = robot;
    r.captures = captures;
    return r;
  }
};

std::unique_ptr<CsqmiGoalSelector> csqmi(CsqmiSelectorOptions options = {}) {
  auto s = CsqmiGoalSelector::create(options);
  EXPECT_TRUE(s.has_value()) << s.error().message;
  return std::move(*s);
}

TEST(CsqmiSelectorTest, GoesWhereTheUnseenIs) {
  const WestMapped scene;
  auto selector = csqmi();
  auto decision = selector->select(scene.request());
  ASSERT_TRUE(decision.has_value()) << decision.error().message;
  ASSERT_EQ(decision->outcome, SelectionOutcome::kGoal) << decision->reason;
  // The door (x = 5 m) is where the east room can be seen from.
  EXPECT_GT(decision->goal->position.x(), 4.0);
  EXPECT_NEAR(decision->goal->position.y(), 3.0, 1.0);
  EXPECT_GT(decision->goal->gain, 5.0);
  EXPECT_GT(decision->goal->travel, 0.5);
  EXPECT_EQ(decision->planner, "csqmi");
  // One candidate per segment, best first.
  EXPECT_EQ(decision->candidates.size(), selector->last_partition().segments.size());
  for (std::size_t i = 1; i < decision->candidates.size(); ++i) {
    if (decision->candidates[i].status == CandidateStatus::kEligible) {
      EXPECT_LE(decision->candidates[i].score, decision->candidates[i - 1].score);
    }
  }
}

TEST(CsqmiSelectorTest, CapturesPartitionTheSkeleton) {
  const WestMapped scene;
  auto selector = csqmi();
  ASSERT_TRUE(selector->select(scene.request()).has_value());
  const auto& p = selector->last_partition();
  EXPECT_EQ(p.cuts.size(), scene.captures.size());
  EXPECT_GE(p.segments.size(), 3u);
  PlanningRequest none = scene.request();
  none.captures = {};
  ASSERT_TRUE(selector->select(none).has_value());
  EXPECT_EQ(selector->last_partition().segments.size(), 1u);
}

TEST(CsqmiSelectorTest, StopsWhenEverythingIsKnown) {
  // Every bin of every cell at the mapper's clamping bounds: nothing left to learn.
  WestMapped scene;
  const auto& g = scene.world.geometry;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      for (int b = 0; b < 4; ++b) {
        scene.mapper.at({x, y}, b) = scene.world.at({x, y}) >= 65 ? 3.5f : -2.0f;
      }
    }
  }
  scene.map = scene.mapper.flatten();
  auto decision = csqmi()->select(scene.request());
  ASSERT_TRUE(decision.has_value());
  EXPECT_EQ(decision->outcome, SelectionOutcome::kInformationExhausted) << decision->reason;
  for (const auto& c : decision->candidates) EXPECT_LT(c.gain, 1e-9);
}

TEST(CsqmiSelectorTest, DistinctGoalsForSeveralRobots) {
  const WestMapped scene;
  auto selector = csqmi();
  auto first = selector->select(scene.request());
  ASSERT_TRUE(first.has_value() && first->goal.has_value());
  const std::vector<Eigen::Vector2d> reserved = {first->goal->position};
  PlanningRequest second = scene.request({1.5, 3.0, 0.0});
  second.reserved = reserved;
  auto other = selector->select(second);
  ASSERT_TRUE(other.has_value() && other->goal.has_value()) << other->reason;
  EXPECT_GE((other->goal->position - first->goal->position).norm(), 0.5);
}

TEST(CsqmiSelectorTest, BlacklistedGoalsAreAvoided) {
  const WestMapped scene;
  auto selector = csqmi();
  auto first = selector->select(scene.request());
  ASSERT_TRUE(first.has_value() && first->goal.has_value());
  const std::vector<Eigen::Vector2d> blacklist = {first->goal->position};
  PlanningRequest again = scene.request();
  again.blacklist = blacklist;
  auto other = selector->select(again);
  ASSERT_TRUE(other.has_value() && other->goal.has_value());
  EXPECT_GE((other->goal->position - first->goal->position).norm(), 0.5);
}

TEST(CsqmiSelectorTest, TravelWeightTradesInformationForDistance) {
  const WestMapped scene;
  const PlanningRequest r = scene.request({0.8, 3.0, 0.0});
  CsqmiSelectorOptions far, near;
  far.score = near.score = "information";
  near.travel_weight = 3.0;
  auto far_goal = csqmi(far)->select(r);
  auto near_goal = csqmi(near)->select(r);
  ASSERT_TRUE(far_goal.has_value() && near_goal.has_value());
  ASSERT_TRUE(far_goal->goal && near_goal->goal);
  EXPECT_LE(near_goal->goal->travel, far_goal->goal->travel);
  EXPECT_LE(near_goal->goal->gain, far_goal->goal->gain);
  for (const auto& c : near_goal->candidates) {
    if (c.status == CandidateStatus::kEligible) {
      EXPECT_NEAR(c.score, c.gain * std::exp(-3.0 * c.travel), 1e-9);
    }
  }
}

// The default score: bits per second of mission time, a capture plus the travel to it.
TEST(CsqmiSelectorTest, RateScoreIsInformationPerSecondOfCaptureAndTravel) {
  const WestMapped scene;
  CsqmiSelectorOptions o;
  o.capture_time = 30.0;
  o.travel_speed = 0.25;
  auto d = csqmi(o)->select(scene.request({0.8, 3.0, 0.0}));
  ASSERT_TRUE(d.has_value() && d->goal);
  for (const auto& c : d->candidates) {
    if (c.status == CandidateStatus::kEligible) {
      EXPECT_NEAR(c.score, c.gain / (30.0 + c.travel / 0.25), 1e-9);
    }
  }
  CsqmiSelectorOptions no_capture_time = o;
  no_capture_time.capture_time = 0.0;
  EXPECT_FALSE(CsqmiGoalSelector::create(no_capture_time).has_value());
}

TEST(CsqmiSelectorTest, CoarseToFineFindsTheSegmentMaxima) {
  // Against every skeleton cell evaluated: the search finds the exhaustive per-segment maximum
  // or a local maximum close to it in value.
  const WestMapped scene;
  CsqmiSelectorOptions every, coarse;
  every.candidate_spacing = 0.0;
  every.exclusion.revisit_radius = coarse.exclusion.revisit_radius = 0.0;
  auto exhaustive = csqmi(every)->select(scene.request());
  auto fast = csqmi(coarse)->select(scene.request());
  ASSERT_TRUE(exhaustive.has_value() && fast.has_value());
  ASSERT_TRUE(exhaustive->goal && fast->goal);
  EXPECT_GE(fast->goal->gain, 0.9 * exhaustive->goal->gain);
  double evaluated_fast = 0, evaluated_all = 0;
  for (const auto& [k, v] : fast->metrics) {
    if (k == "panoramas_evaluated") evaluated_fast = v;
  }
  for (const auto& [k, v] : exhaustive->metrics) {
    if (k == "panoramas_evaluated") evaluated_all = v;
  }
  EXPECT_LT(evaluated_fast, 0.5 * evaluated_all);
}

TEST(CsqmiSelectorTest, RejectsMismatchedOrMissingAngleGrid) {
  const WestMapped scene;
  auto selector = csqmi();
  PlanningRequest r = scene.request();
  r.angle_grid = nullptr;
  auto missing = selector->select(r);
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, PlannerError::kInvalidInput);
  mapping::DenseAngleGrid small = scene.mapper.grid;
  small.geometry.width = 10;
  r.angle_grid = &small;
  EXPECT_FALSE(selector->select(r).has_value());
}

TEST(CsqmiSelectorTest, RobotOutsideFreeSpace) {
  const WestMapped scene;
  auto decision = csqmi()->select(scene.request({-3.0, -3.0, 0.0}));
  ASSERT_TRUE(decision.has_value());
  EXPECT_EQ(decision->outcome, SelectionOutcome::kNoFreeSpace);
}

TEST(ValidationTest, SkeletonChoiceAgainstTheExhaustiveMaximum) {
  const WestMapped scene;
  auto v = validate_skeleton_choice(CsqmiSelectorOptions{}, scene.request(), {.stride = 1});
  ASSERT_TRUE(v.has_value()) << v.error().message;
  ASSERT_TRUE(v->has_choice);
  EXPECT_GT(v->cells_evaluated, 1000u);
  EXPECT_GE(v->free_space_bits, v->skeleton_bits - 1e-9);  // the skeleton is part of the region
  EXPECT_LE(v->value_fraction, 1.0 + 1e-9);
  EXPECT_GT(v->value_fraction, 0.5);
  EXPECT_LT(v->distance, 2.0);
  EXPECT_NEAR(v->distance, (v->chosen - v->free_space_best).norm(), 1e-12);
}

TEST(FinishDecisionTest, OrdersMarksAndExplains) {
  std::vector<Candidate> c(4);
  c[0].gain = 3.0;
  c[0].score = 1.0;
  c[1].gain = 0.1;  // below threshold
  c[1].score = 5.0;
  c[2].gain = 9.0;
  c[2].score = 9.0;
  c[2].status = CandidateStatus::kBlacklisted;
  c[3].gain = 4.0;
  c[3].score = 2.0;
  const GoalDecision d = finish_decision("x", c, 1.0);
  ASSERT_EQ(d.outcome, SelectionOutcome::kGoal);
  EXPECT_DOUBLE_EQ(d.goal->score, 2.0);
  EXPECT_EQ(d.candidates[0].status, CandidateStatus::kEligible);
  EXPECT_EQ(d.candidates[1].status, CandidateStatus::kEligible);
  EXPECT_NE(d.candidates[2].status, CandidateStatus::kEligible);
  const GoalDecision low = finish_decision("x", {c[1]}, 1.0);
  EXPECT_EQ(low.outcome, SelectionOutcome::kInformationExhausted);
  EXPECT_NE(low.reason.find("below the threshold"), std::string::npos);
  EXPECT_EQ(finish_decision("x", {c[2]}, 1.0).outcome, SelectionOutcome::kAllExcluded);
  EXPECT_EQ(finish_decision("x", {}, 1.0).outcome, SelectionOutcome::kNoCandidates);
}

TEST(GoalSelectorFactoryTest, MakesTheBuiltinsByNameAndTakesNewOnes) {
  GoalSelectorFactory factory = builtin_goal_selectors();
  const auto names = factory.names();
  EXPECT_EQ(names, (std::vector<std::string>{"csqmi", "frontier", "teleop", "nbv_lines"}));
  for (const auto& name : names) {
    if (name == "teleop") continue;  // needs the building's map (TeleopTest)
    auto s = factory.make(name, {});
    ASSERT_TRUE(s.has_value()) << name << ": " << s.error().message;
    EXPECT_EQ((*s)->name(), name);
  }
  auto unknown = factory.make("nbv_labels", {});
  ASSERT_FALSE(unknown.has_value());
  EXPECT_EQ(unknown.error().code, PlannerError::kUnknownPlanner);
  EXPECT_NE(unknown.error().message.find("frontier"), std::string::npos);
  factory.add(GoalSelectorPlugin::of<NbvLinesOptions>(
      "nbv_labels", "nbv_lines under another name", NbvLinesOptions::schema(),
      [](const NbvLinesOptions& o, const PlannerCommon&) { return make_nbv_lines(o); }));
  EXPECT_TRUE(factory.make("nbv_labels", {}).has_value());
  auto csqmi = factory.find("csqmi");
  ASSERT_TRUE(csqmi.has_value());
  options::OptionSet bad = (*csqmi)->default_options();
  const options::Field* sigma = bad.find("sigma");
  ASSERT_NE(sigma, nullptr);
  EXPECT_TRUE(bad.set(*sigma, 0.0).has_value()) << "sigma = 0 is outside its range";
  CsqmiSelectorOptions zero_sigma;
  zero_sigma.csqmi.sigma = 0.0;
  EXPECT_FALSE((*csqmi)
                   ->make(options::OptionSet::of(CsqmiSelectorOptions::schema(), zero_sigma))
                   .has_value());
}

TEST(GoalSelectorPluginTest, EachPlannerDeclaresItsOwnOptionsOnce) {
  const GoalSelectorFactory factory = builtin_goal_selectors();
  auto csqmi = factory.find("csqmi");
  ASSERT_TRUE(csqmi.has_value());
  const options::OptionSet o = (*csqmi)->default_options();
  for (const char* name :
       {"beams", "sigma", "independence_threshold", "min_information", "travel_weight",
        "candidate_spacing", "free_threshold", "min_branch_length", "cut_radius"}) {
    EXPECT_NE(o.find(name), nullptr) << name;
  }
  // Shared by every planner: set by the manager from its own parameters (the sensor range is
  // the camera's depth range).
  for (const char* name : {"clearance", "goal_separation", "min_range", "max_range"}) {
    EXPECT_EQ(o.find(name), nullptr) << name;
  }
  const options::Field* beams = o.find("beams");
  ASSERT_NE(beams, nullptr);
  ASSERT_TRUE(beams->integer_range.has_value());
  EXPECT_EQ(beams->integer_range->min, 1);
  EXPECT_EQ(beams->integer_range->max, 100000);
  EXPECT_EQ(std::get<std::int64_t>(o.get(*beams)), CsqmiOptions{}.beams);
  // The range the schema states is the one validate() enforces.
  CsqmiOptions too_many;
  too_many.beams = 100001;
  EXPECT_FALSE(too_many.validate().has_value());

  auto lines = factory.find("nbv_lines");
  ASSERT_TRUE(lines.has_value());
  const options::OptionSet l = (*lines)->default_options();
  for (const char* name : {"samples", "seed", "headings", "c1", "c2", "min_gain", "min_gap",
                           "min_line_length", "hough_votes"}) {
    EXPECT_NE(l.find(name), nullptr) << name;
  }
  EXPECT_EQ(l.find("sensor_range"), nullptr);
}

TEST(GoalSelectorPluginTest, PlannersPredictTheCamerasDepthRange) {
  const GoalSelectorFactory factory = builtin_goal_selectors();
  PlannerCommon common;
  common.camera.depth_min = 0.6;
  common.camera.depth_max = 4.2;
  auto csqmi = factory.make("csqmi", common);
  ASSERT_TRUE(csqmi.has_value()) << csqmi.error().message;
  const auto* c = dynamic_cast<const CsqmiGoalSelector*>(csqmi->get());
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->options().csqmi.min_range, 0.6);
  EXPECT_EQ(c->options().csqmi.max_range, 4.2);
  // An impossible range is refused like any bad option.
  common.camera.depth_min = 5.0;
  auto bad = factory.make("csqmi", common);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, PlannerError::kInvalidOptions);
}

TEST(GoalSelectorPluginTest, TheSharedClearanceReachesThePlanner) {
  const GoalSelectorFactory factory = builtin_goal_selectors();
  auto frontier = factory.find("frontier");
  ASSERT_TRUE(frontier.has_value());
  PlannerCommon bad;
  bad.exclusion.goal_separation = -1.0;
  auto made = (*frontier)->make(bad);
  ASSERT_FALSE(made.has_value());
  EXPECT_EQ(made.error().code, PlannerError::kInvalidOptions);
}

}  // namespace
}  // namespace vantage::planner
