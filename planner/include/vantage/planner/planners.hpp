#pragma once
// The goal selectors by name: csqmi, frontier, nbv_lines, and whatever another module registers
// (perception adds its object-map planners with add()). A composition builds one factory, adds
// to it, then makes the selector its parameters name.

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <vantage/planner/csqmi_selector.hpp>
#include <vantage/planner/frontier.hpp>
#include <vantage/planner/goal_selector.hpp>
#include <vantage/planner/nbv_lines.hpp>

namespace vantage::planner {

struct NbvLinesOptions {
  SampledViewOptions sampling;
  AssumedLinesOptions lines;
};

/// Options of the built-in selectors; each reads its own part.
struct GoalSelectorOptions {
  CsqmiSelectorOptions csqmi;
  FrontierOptions frontier;
  NbvLinesOptions nbv_lines;
};

/// The nbv_lines planner: sampled views scored with the assumed-lines gain.
PlannerResult<std::unique_ptr<GoalSelector>> make_nbv_lines(const NbvLinesOptions& options);

using GoalSelectorMaker =
    std::function<PlannerResult<std::unique_ptr<GoalSelector>>(const GoalSelectorOptions&)>;

class GoalSelectorFactory {
 public:
  /// Registers (or replaces) the maker of `name`.
  void add(std::string name, GoalSelectorMaker maker);
  PlannerResult<std::unique_ptr<GoalSelector>> make(std::string_view name,
                                                    const GoalSelectorOptions& options) const;
  std::vector<std::string> names() const;

 private:
  std::vector<std::pair<std::string, GoalSelectorMaker>> makers_;
};

/// A factory holding csqmi, frontier and nbv_lines.
GoalSelectorFactory builtin_goal_selectors();

}  // namespace vantage::planner
