#pragma once
// The goal selectors by name: csqmi, frontier, nbv_lines, and whatever another module registers
// (perception adds its object-map planners with add()). A composition builds one factory, adds
// to it, then makes the selector its parameters name.

#include <functional>
#include <memory>
#include <mutex>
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

/// The selectors of the process: builtin_goal_selectors() plus what other modules added, the
/// factory a component (the exploration manager) makes its selector from. A module adds its
/// selectors before that component is created, e.g. perception's label planners:
///   GoalSelectorRegistry::instance().extend(
///       [&](GoalSelectorFactory& f) { perception::add_label_planners(f, options); });
/// Thread safe.
class GoalSelectorRegistry {
 public:
  static GoalSelectorRegistry& instance();
  /// Registers (or replaces) the maker of `name`.
  void add(std::string name, GoalSelectorMaker maker);
  /// Runs `extend` on the registry's factory (for functions that add to a factory).
  void extend(const std::function<void(GoalSelectorFactory&)>& extend);
  /// A copy of the factory as it is now.
  GoalSelectorFactory factory() const;

 private:
  GoalSelectorRegistry();
  mutable std::mutex mutex_;
  GoalSelectorFactory factory_;
};

}  // namespace vantage::planner
