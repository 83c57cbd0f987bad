#include <algorithm>

#include <fmt/format.h>

#include <vantage/planner/planners.hpp>

namespace vantage::planner {

PlannerResult<std::unique_ptr<GoalSelector>> make_nbv_lines(const NbvLinesOptions& options) {
  auto gain = AssumedLinesGain::create(options.lines);
  if (!gain) return std::unexpected(gain.error());
  std::vector<WeightedGain> gains;
  gains.push_back({std::move(*gain), 1.0});
  auto selector = SampledViewSelector::create("nbv_lines", options.sampling, std::move(gains));
  if (!selector) return std::unexpected(selector.error());
  return std::unique_ptr<GoalSelector>(std::move(*selector));
}

void GoalSelectorFactory::add(std::string name, GoalSelectorMaker maker) {
  for (auto& [existing, m] : makers_) {
    if (existing == name) {
      m = std::move(maker);
      return;
    }
  }
  makers_.emplace_back(std::move(name), std::move(maker));
}

PlannerResult<std::unique_ptr<GoalSelector>> GoalSelectorFactory::make(
    std::string_view name, const GoalSelectorOptions& options) const {
  for (const auto& [existing, maker] : makers_) {
    if (existing == name) return maker(options);
  }
  return fail(PlannerError::kUnknownPlanner, "unknown planner '{}' (known: {})", name,
              fmt::join(names(), ", "));
}

std::vector<std::string> GoalSelectorFactory::names() const {
  std::vector<std::string> out;
  for (const auto& [name, maker] : makers_) out.push_back(name);
  return out;
}

GoalSelectorFactory builtin_goal_selectors() {
  GoalSelectorFactory f;
  f.add("csqmi", [](const GoalSelectorOptions& o) -> PlannerResult<std::unique_ptr<GoalSelector>> {
    auto s = CsqmiGoalSelector::create(o.csqmi);
    if (!s) return std::unexpected(s.error());
    return std::unique_ptr<GoalSelector>(std::move(*s));
  });
  f.add("frontier",
        [](const GoalSelectorOptions& o) -> PlannerResult<std::unique_ptr<GoalSelector>> {
          auto s = FrontierGoalSelector::create(o.frontier);
          if (!s) return std::unexpected(s.error());
          return std::unique_ptr<GoalSelector>(std::move(*s));
        });
  f.add("nbv_lines", [](const GoalSelectorOptions& o) { return make_nbv_lines(o.nbv_lines); });
  return f;
}

GoalSelectorRegistry::GoalSelectorRegistry() : factory_(builtin_goal_selectors()) {}

GoalSelectorRegistry& GoalSelectorRegistry::instance() {
  static GoalSelectorRegistry registry;
  return registry;
}

void GoalSelectorRegistry::add(std::string name, GoalSelectorMaker maker) {
  const std::lock_guard lock(mutex_);
  factory_.add(std::move(name), std::move(maker));
}

void GoalSelectorRegistry::extend(const std::function<void(GoalSelectorFactory&)>& extend) {
  const std::lock_guard lock(mutex_);
  extend(factory_);
}

GoalSelectorFactory GoalSelectorRegistry::factory() const {
  const std::lock_guard lock(mutex_);
  return factory_;
}

}  // namespace vantage::planner
