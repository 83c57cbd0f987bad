#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include <vantage/base/options.hpp>
#include <vantage/planner/goal_selector.hpp>

namespace vantage::planner {

std::string_view to_string(CandidateStatus status) {
  switch (status) {
    case CandidateStatus::kEligible:
      return "eligible";
    case CandidateStatus::kLowGain:
      return "low_gain";
    case CandidateStatus::kReserved:
      return "reserved";
    case CandidateStatus::kBlacklisted:
      return "blacklisted";
    case CandidateStatus::kUnreachable:
      return "unreachable";
  }
  return "unknown";
}

std::string_view to_string(SelectionOutcome outcome) {
  switch (outcome) {
    case SelectionOutcome::kGoal:
      return "goal";
    case SelectionOutcome::kNoCandidates:
      return "no_candidates";
    case SelectionOutcome::kInformationExhausted:
      return "information_exhausted";
    case SelectionOutcome::kAllExcluded:
      return "all_excluded";
    case SelectionOutcome::kNoFreeSpace:
      return "no_free_space";
  }
  return "unknown";
}

const options::Schema<ExclusionOptions>& ExclusionOptions::schema() {
  static const options::Schema<ExclusionOptions> s = [] {
    options::Schema<ExclusionOptions> o;
    o.add("goal_separation", &ExclusionOptions::goal_separation, {0.0, 100.0}, "m",
          "Distance a goal keeps from another robot's goal")
        .add("blacklist_radius", &ExclusionOptions::blacklist_radius, {0.0, 100.0}, "m",
             "Distance a goal keeps from unreachable goals")
        .add("revisit_radius", &ExclusionOptions::revisit_radius, {0.0, 100.0}, "m",
             "Distance a goal keeps from past captures (what one did not see, a second one "
             "there will not); 0 = off");
    return o;
  }();
  return s;
}

PlannerResult<void> ExclusionOptions::validate() const {
  if (auto e = schema().check_fields(*this)) return fail(PlannerError::kInvalidOptions, "{}", *e);
  return {};
}

CandidateStatus exclusion_status(const PlanningRequest& request, const Eigen::Vector2d& position,
                                 const ExclusionOptions& options) {
  for (const Eigen::Vector2d& b : request.blacklist) {
    if ((b - position).norm() < options.blacklist_radius) return CandidateStatus::kBlacklisted;
  }
  for (const Eigen::Vector2d& r : request.reserved) {
    if ((r - position).norm() < options.goal_separation) return CandidateStatus::kReserved;
  }
  for (const Eigen::Vector2d& c : request.captures) {
    if ((c - position).norm() < options.revisit_radius) return CandidateStatus::kLowGain;
  }
  return CandidateStatus::kEligible;
}

GoalDecision finish_decision(std::string planner, std::vector<Candidate> candidates,
                             double min_gain) {
  GoalDecision d;
  d.planner = std::move(planner);
  std::size_t low = 0, excluded = 0;
  for (Candidate& c : candidates) {
    if (c.status == CandidateStatus::kEligible && c.gain < min_gain) {
      c.status = CandidateStatus::kLowGain;
    }
    if (c.status == CandidateStatus::kLowGain) ++low;
    if (c.status != CandidateStatus::kEligible && c.status != CandidateStatus::kLowGain) ++excluded;
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) {
                     const bool ea = a.status == CandidateStatus::kEligible;
                     const bool eb = b.status == CandidateStatus::kEligible;
                     if (ea != eb) return ea;
                     return a.score > b.score;
                   });
  d.candidates = std::move(candidates);
  if (d.candidates.empty()) {
    d.outcome = SelectionOutcome::kNoCandidates;
    d.reason = "no candidates";
  } else if (d.candidates.front().status == CandidateStatus::kEligible) {
    d.outcome = SelectionOutcome::kGoal;
    d.goal = d.candidates.front();
    d.reason = fmt::format("goal ({:.2f}, {:.2f}) gain {:.3f} travel {:.2f} m score {:.3f}",
                           d.goal->position.x(), d.goal->position.y(), d.goal->gain, d.goal->travel,
                           d.goal->score);
  } else if (low > 0 && excluded == 0) {
    d.outcome = SelectionOutcome::kInformationExhausted;
    double best = 0.0;
    for (const Candidate& c : d.candidates) best = std::max(best, c.gain);
    d.reason = fmt::format("best gain {:.4f} is below the threshold {:.4f}", best, min_gain);
  } else {
    d.outcome = SelectionOutcome::kAllExcluded;
    d.reason = fmt::format(
        "{} candidates excluded (reserved, blacklisted or unreachable), {} "
        "below the gain threshold",
        excluded, low);
  }
  return d;
}

PlannerResult<void> check_request(const PlanningRequest& request, bool needs_angle_grid) {
  if (request.map == nullptr) {
    return fail(PlannerError::kInvalidInput, "planning request without a map");
  }
  const grid::GridGeometry& g = request.map->geometry;
  if (g.width <= 0 || g.height <= 0 || !(g.resolution > 0.0) ||
      request.map->cells.size() != g.cell_count()) {
    return fail(PlannerError::kInvalidInput, "map of {}x{} cells holds {} values", g.width,
                g.height, request.map->cells.size());
  }
  if (const grid::OccupancyGrid* u = request.label_uncertainty; u != nullptr) {
    const grid::GridGeometry& ug = u->geometry;
    if (ug.width <= 0 || ug.height <= 0 || !(ug.resolution > 0.0) ||
        u->cells.size() != ug.cell_count()) {
      return fail(PlannerError::kInvalidInput,
                  "label uncertainty grid of {}x{} cells holds {} values", ug.width, ug.height,
                  u->cells.size());
    }
  }
  if (needs_angle_grid) {
    if (request.angle_grid == nullptr) {
      return fail(PlannerError::kInvalidInput, "this planner needs the angle grid");
    }
    const grid::GridGeometry& a = request.angle_grid->geometry;
    if (a.width != g.width || a.height != g.height ||
        std::abs(a.resolution - g.resolution) > 1e-9 || (a.origin - g.origin).norm() > 1e-6) {
      return fail(PlannerError::kInvalidInput,
                  "angle grid ({}x{} at {} m, origin {:.3f},{:.3f}) does not match the map "
                  "({}x{} at {} m, origin {:.3f},{:.3f})",
                  a.width, a.height, a.resolution, a.origin.x(), a.origin.y(), g.width, g.height,
                  g.resolution, g.origin.x(), g.origin.y());
    }
  }
  return {};
}

}  // namespace vantage::planner
