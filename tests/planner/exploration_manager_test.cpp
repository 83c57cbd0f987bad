#include <deque>

#include <gtest/gtest.h>

#include <vantage/planner/exploration_manager.hpp>
#include <vantage/planner/planners.hpp>

#include "test_worlds.hpp"

namespace vantage::planner {
namespace {

using testing::AngleMapper;

// A goal selector that returns prepared decisions in turn and keeps what it was asked, to
// drive the manager's state machine through chosen situations.
class ScriptedSelector final : public GoalSelector {
 public:
  struct Log {
    std::vector<std::vector<Eigen::Vector2d>> blacklists, captures;
  };
  ScriptedSelector(std::deque<GoalDecision> script, Log* log)
      : script_(std::move(script)), log_(log) {}
  std::string_view name() const override { return "scripted"; }
  PlannerResult<GoalDecision> select(const PlanningRequest& r) override {
    log_->blacklists.emplace_back(r.blacklist.begin(), r.blacklist.end());
    log_->captures.emplace_back(r.captures.begin(), r.captures.end());
    if (script_.empty()) return fail(PlannerError::kInvalidInput, "script exhausted");
    GoalDecision d = std::move(script_.front());
    script_.pop_front();
    return d;
  }

 private:
  std::deque<GoalDecision> script_;
  Log* log_;
};

GoalDecision goal_at(double x, double y, double gain = 10.0) {
  Candidate c;
  c.position = {x, y};
  c.gain = gain;
  c.score = gain;
  return finish_decision("scripted", {c}, 1.0);
}

GoalDecision nothing_left() {
  Candidate c;
  c.gain = 0.1;
  return finish_decision("scripted", {c}, 1.0);
}

struct Harness {
  grid::OccupancyGrid map = testing::blank_map(10, 10, grid::kFree);
  ScriptedSelector::Log log;
  std::optional<ExplorationManager> manager;
  Harness(std::deque<GoalDecision> script, ExplorationOptions options = {}) {
    auto m = ExplorationManager::create(
        options, std::make_unique<ScriptedSelector>(std::move(script), &log));
    EXPECT_TRUE(m.has_value());
    manager.emplace(std::move(*m));
  }
  ManagerAction plan(Time t, Pose2 p) { return manager->plan(t, p, map, nullptr); }
};

Time at(double s) {
  return Time::from_seconds(s);
}

TEST(ExplorationManagerTest, CaptureChooseNavigateCaptureUntilNothingIsLeft) {
  Harness h({goal_at(2.0, 0.0), goal_at(4.0, 0.0), nothing_left()});
  auto& m = *h.manager;
  EXPECT_EQ(m.state(), MissionState::kIdle);
  EXPECT_EQ(m.start(at(0), {0, 0, 0}).kind, ActionKind::kCapturePanorama);
  EXPECT_EQ(m.state(), MissionState::kCapturing);
  EXPECT_EQ(m.capture_finished(at(25), {0, 0, 0}).kind, ActionKind::kPlan);
  EXPECT_EQ(m.state(), MissionState::kPlanning);
  const ManagerAction go = h.plan(at(26), {0, 0, 0});
  ASSERT_EQ(go.kind, ActionKind::kNavigate);
  EXPECT_EQ(go.goal, Eigen::Vector2d(2.0, 0.0));
  EXPECT_EQ(m.state(), MissionState::kNavigating);
  EXPECT_EQ(m.update(at(30), {1, 0, 0}).kind, ActionKind::kNone);
  EXPECT_EQ(m.navigation_finished(at(35), {2, 0, 0}, true).kind, ActionKind::kCapturePanorama);
  EXPECT_EQ(m.capture_finished(at(60), {2, 0, 0}).kind, ActionKind::kPlan);
  EXPECT_EQ(h.plan(at(61), {2, 0, 0}).kind, ActionKind::kNavigate);
  EXPECT_EQ(m.navigation_finished(at(70), {4, 0, 0}, true).kind, ActionKind::kCapturePanorama);
  EXPECT_EQ(m.capture_finished(at(95), {4, 0, 0}).kind, ActionKind::kPlan);
  EXPECT_EQ(h.plan(at(96), {4, 0, 0}).kind, ActionKind::kStop);
  EXPECT_EQ(m.state(), MissionState::kFinished);
  EXPECT_EQ(m.stop_reason(), StopReason::kInformationExhausted);
  // Three decisions recorded, the last one ending the mission; captures in order.
  ASSERT_EQ(m.decisions().size(), 3u);
  EXPECT_EQ(m.decisions()[0].index, 0);
  EXPECT_EQ(m.decisions()[2].stop, StopReason::kInformationExhausted);
  EXPECT_EQ(m.decisions()[1].panoramas, 2);
  EXPECT_EQ(m.captures().size(), 3u);
  EXPECT_EQ(h.log.captures[2].size(), 3u);
  EXPECT_NEAR(m.distance_driven(), 4.0, 1e-12);
  // Events after the mission are ignored.
  EXPECT_EQ(m.update(at(100), {5, 0, 0}).kind, ActionKind::kNone);
  EXPECT_FALSE(m.events().empty());
}

TEST(ExplorationManagerTest, UnreachableGoalsAreBlacklistedAndPlannedAround) {
  Harness h({goal_at(2.0, 0.0), goal_at(0.0, 3.0), nothing_left()});
  auto& m = *h.manager;
  m.start(at(0), {0, 0, 0});
  m.capture_finished(at(25), {0, 0, 0});
  ASSERT_EQ(h.plan(at(26), {0, 0, 0}).kind, ActionKind::kNavigate);
  EXPECT_EQ(m.navigation_finished(at(40), {0.5, 0, 0}, false, "no path").kind, ActionKind::kPlan);
  ASSERT_EQ(m.blacklist().size(), 1u);
  EXPECT_EQ(m.blacklist()[0], Eigen::Vector2d(2.0, 0.0));
  ASSERT_EQ(h.plan(at(41), {0.5, 0, 0}).kind, ActionKind::kNavigate);
  ASSERT_EQ(h.log.blacklists.size(), 2u);
  EXPECT_TRUE(h.log.blacklists[0].empty());
  ASSERT_EQ(h.log.blacklists[1].size(), 1u);  // the planner was told
  EXPECT_EQ(m.navigation_finished(at(50), {0, 3, 0}, true).kind, ActionKind::kCapturePanorama);
}

TEST(ExplorationManagerTest, TooManyFailuresInARowStopTheMission) {
  Harness h({goal_at(1, 0), goal_at(2, 0), goal_at(3, 0)},
            ExplorationOptions{.budget = {}, .max_consecutive_failures = 2});
  auto& m = *h.manager;
  m.start(at(0), {0, 0, 0});
  m.capture_finished(at(1), {0, 0, 0});
  h.plan(at(2), {0, 0, 0});
  EXPECT_EQ(m.navigation_finished(at(3), {0, 0, 0}, false).kind, ActionKind::kPlan);
  h.plan(at(4), {0, 0, 0});
  EXPECT_EQ(m.navigation_finished(at(5), {0, 0, 0}, false).kind, ActionKind::kStop);
  EXPECT_EQ(m.stop_reason(), StopReason::kTooManyFailures);
  EXPECT_EQ(m.blacklist().size(), 2u);
}

TEST(ExplorationManagerTest, FailureAfterDrivingTowardsTheGoalStartsTheCountAfresh) {
  // Goals lost to what the map learnt on the way are not a stuck robot: only failures without
  // progress (under progress_distance from the start of the navigation) add up.
  Harness h({goal_at(5, 0), goal_at(9, 0), goal_at(9, 5), goal_at(9, 6)},
            ExplorationOptions{.budget = {}, .max_consecutive_failures = 2,
                               .progress_distance = 1.0});
  auto& m = *h.manager;
  m.start(at(0), {0, 0, 0});
  m.capture_finished(at(1), {0, 0, 0});
  h.plan(at(2), {0, 0, 0});
  EXPECT_EQ(m.navigation_finished(at(3), {3, 0, 0}, false, "no path").kind, ActionKind::kPlan);
  h.plan(at(4), {3, 0, 0});
  EXPECT_EQ(m.navigation_finished(at(5), {7, 0, 0}, false, "no path").kind, ActionKind::kPlan);
  h.plan(at(6), {7, 0, 0});
  EXPECT_EQ(m.navigation_finished(at(7), {7, 0.5, 0}, false, "blocked").kind, ActionKind::kStop);
  EXPECT_EQ(m.stop_reason(), StopReason::kTooManyFailures);
  EXPECT_EQ(m.blacklist().size(), 3u);
}

TEST(ExplorationManagerTest, BudgetsEndTheMission) {
  {
    Harness h({goal_at(1, 0)}, ExplorationOptions{.budget = {.panoramas = 1}});
    h.manager->start(at(0), {0, 0, 0});
    EXPECT_EQ(h.manager->capture_finished(at(25), {0, 0, 0}).kind, ActionKind::kStop);
    EXPECT_EQ(h.manager->stop_reason(), StopReason::kPanoramaBudget);
  }
  {
    Harness h({goal_at(10, 0)}, ExplorationOptions{.budget = {.time = 60.0}});
    auto& m = *h.manager;
    m.start(at(100), {0, 0, 0});
    m.capture_finished(at(125), {0, 0, 0});
    h.plan(at(126), {0, 0, 0});
    EXPECT_EQ(m.update(at(159), {1, 0, 0}).kind, ActionKind::kNone);
    EXPECT_EQ(m.update(at(160), {2, 0, 0}).kind, ActionKind::kStop);
    EXPECT_EQ(m.stop_reason(), StopReason::kTimeBudget);
    EXPECT_DOUBLE_EQ(m.elapsed(at(160)), 60.0);
  }
  {
    Harness h({goal_at(10, 0)}, ExplorationOptions{.budget = {.distance = 3.0}});
    auto& m = *h.manager;
    m.start(at(0), {0, 0, 0});
    m.capture_finished(at(25), {0, 0, 0});
    h.plan(at(26), {0, 0, 0});
    EXPECT_EQ(m.update(at(30), {2.0, 0, 0}).kind, ActionKind::kNone);
    EXPECT_EQ(m.update(at(31), {3.5, 0, 0}).kind, ActionKind::kStop);
    EXPECT_EQ(m.stop_reason(), StopReason::kDistanceBudget);
  }
}

TEST(ExplorationManagerTest, PlannerOutcomesBecomeStopReasons) {
  GoalDecision excluded;
  {
    Candidate c;
    c.gain = 5.0;
    c.status = CandidateStatus::kBlacklisted;
    excluded = finish_decision("scripted", {c}, 1.0);
  }
  GoalDecision no_free = finish_decision("scripted", {}, 1.0);
  no_free.outcome = SelectionOutcome::kNoFreeSpace;
  const std::vector<std::pair<GoalDecision, StopReason>> cases = {
      {finish_decision("scripted", {}, 1.0), StopReason::kNoCandidates},
      {excluded, StopReason::kAllExcluded},
      {no_free, StopReason::kNoFreeSpace}};
  for (const auto& [decision, reason] : cases) {
    Harness h({decision});
    h.manager->start(at(0), {0, 0, 0});
    h.manager->capture_finished(at(1), {0, 0, 0});
    EXPECT_EQ(h.plan(at(2), {0, 0, 0}).kind, ActionKind::kStop);
    EXPECT_EQ(h.manager->stop_reason(), reason);
    EXPECT_EQ(h.manager->decisions().back().stop, reason);
  }
  Harness broken({});  // the selector fails
  broken.manager->start(at(0), {0, 0, 0});
  broken.manager->capture_finished(at(1), {0, 0, 0});
  EXPECT_EQ(broken.plan(at(2), {0, 0, 0}).kind, ActionKind::kStop);
  EXPECT_EQ(broken.manager->stop_reason(), StopReason::kPlannerError);
  EXPECT_NE(broken.manager->decisions().back().decision.reason.find("script exhausted"),
            std::string::npos);
}

TEST(ExplorationManagerTest, RejectsBadOptions) {
  EXPECT_FALSE(ExplorationManager::create(
                   {.budget = {.panoramas = 0}},
                   std::make_unique<ScriptedSelector>(std::deque<GoalDecision>{}, nullptr))
                   .has_value());
  EXPECT_FALSE(ExplorationManager::create({}, nullptr).has_value());
}

// The whole loop on the two-room world with a stand-in mapper; the robot is placed at each goal
// (navigation is tested on its own).
struct LoopResult {
  StopReason stop = StopReason::kNone;
  std::size_t panoramas = 0;
  double explored = 0.0;
};

LoopResult explore(const std::string& planner, int max_panoramas) {
  const auto world = testing::two_rooms();
  AngleMapper mapper(world.geometry);
  auto selector = builtin_goal_selectors().make(planner, {});
  EXPECT_TRUE(selector.has_value());
  auto m =
      ExplorationManager::create({.budget = {.panoramas = max_panoramas}}, std::move(*selector));
  Pose2 pose{1.5, 3.0, 0.0};
  Time now;
  ManagerAction a = m->start(now, pose);
  grid::OccupancyGrid map;
  for (int step = 0; step < 200 && a.kind != ActionKind::kStop; ++step) {
    now += from_seconds(30.0);
    switch (a.kind) {
      case ActionKind::kCapturePanorama:
        mapper.insert_panorama(world, pose.translation());
        map = mapper.flatten();
        a = m->capture_finished(now, pose);
        break;
      case ActionKind::kPlan:
        a = m->plan(now, pose, map, &mapper.grid);
        break;
      case ActionKind::kNavigate:
        pose = {a.goal.x(), a.goal.y(), a.yaw};
        a = m->navigation_finished(now, pose, true);
        break;
      default:
        ADD_FAILURE() << "unexpected action " << to_string(a.kind);
        a.kind = ActionKind::kStop;
    }
  }
  return {m->stop_reason(), m->captures().size(), testing::explored_fraction(world, map)};
}

TEST(ExplorationLoopTest, CsqmiExploresUntilTheInformationIsExhausted) {
  const LoopResult r = explore("csqmi", 40);
  EXPECT_EQ(r.stop, StopReason::kInformationExhausted);
  EXPECT_GT(r.explored, 0.99);
  EXPECT_GE(r.panoramas, 4u);  // more than coverage needs: new perspectives
}

TEST(ExplorationLoopTest, FrontierExploresUntilNoFrontierIsLeft) {
  const LoopResult r = explore("frontier", 40);
  EXPECT_EQ(r.stop, StopReason::kNoCandidates);
  EXPECT_GT(r.explored, 0.99);
  EXPECT_LT(r.panoramas, explore("csqmi", 40).panoramas);
}

}  // namespace
}  // namespace vantage::planner
