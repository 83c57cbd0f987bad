#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <vantage/base/options.hpp>
#include <vantage/planner/planners.hpp>

namespace vantage::planner {

PlannerResult<void> NbvLinesOptions::validate() const {
  if (auto ok = sampling.validate(); !ok) return ok;
  return lines.validate();
}

const options::Schema<NbvLinesOptions>& NbvLinesOptions::schema() {
  static const options::Schema<NbvLinesOptions> s = [] {
    options::Schema<AssumedLinesOptions> lines = AssumedLinesOptions::schema();
    // Thresholds from the sampler, the sensor range from the camera (PlannerCommon).
    lines.without("free_threshold").without("occupied_threshold").without("sensor_range");
    options::Schema<NbvLinesOptions> o;
    o.nest("", &NbvLinesOptions::sampling, SampledViewOptions::schema())
        .without("clearance")  // the robot's radius, shared by every planner (PlannerCommon)
        .nest("", &NbvLinesOptions::lines, lines)
        .check_with([](const NbvLinesOptions& v) { return v.validate(); });
    return o;
  }();
  return s;
}

PlannerResult<std::unique_ptr<GoalSelector>> make_nbv_lines(const NbvLinesOptions& options) {
  auto gain = AssumedLinesGain::create(options.lines);
  if (!gain) return std::unexpected(gain.error());
  std::vector<WeightedGain> gains;
  gains.push_back({std::move(*gain), 1.0});
  auto selector = SampledViewSelector::create("nbv_lines", options.sampling, std::move(gains));
  if (!selector) return std::unexpected(selector.error());
  return std::unique_ptr<GoalSelector>(std::move(*selector));
}

GoalSelectorPlugin::GoalSelectorPlugin(std::string name, std::string description,
                                       options::OptionSet defaults, Maker maker)
    : name_(std::move(name)),
      description_(std::move(description)),
      defaults_(std::move(defaults)),
      maker_(std::move(maker)) {}

PlannerResult<std::unique_ptr<GoalSelector>> GoalSelectorPlugin::make(
    const options::OptionSet& options, const PlannerCommon& common) const {
  if (auto ok = common.exclusion.validate(); !ok) return std::unexpected(ok.error());
  if (!(common.clearance >= 0.0 && common.clearance <= 10.0)) {
    return fail(PlannerError::kInvalidOptions, "{}: the clearance must be in [0, 10] m, got {}",
                name_, common.clearance);
  }
  for (const options::Field& f : options.fields()) {
    options::OptionSet probe = options.clone();
    if (auto e = probe.set(f, options.get(f))) {
      return fail(PlannerError::kInvalidOptions, "{}.{}", name_, *e);
    }
  }
  if (auto e = options.check()) return fail(PlannerError::kInvalidOptions, "{}: {}", name_, *e);
  return maker_(options, common);
}

void GoalSelectorFactory::add(GoalSelectorPlugin plugin) {
  for (auto& p : plugins_) {
    if (p.name() == plugin.name()) {
      p = std::move(plugin);
      return;
    }
  }
  plugins_.push_back(std::move(plugin));
}

PlannerResult<const GoalSelectorPlugin*> GoalSelectorFactory::find(std::string_view name) const {
  for (const auto& p : plugins_) {
    if (p.name() == name) return &p;
  }
  return fail(PlannerError::kUnknownPlanner, "unknown planner '{}' (known: {})", name,
              fmt::join(names(), ", "));
}

PlannerResult<std::unique_ptr<GoalSelector>> GoalSelectorFactory::make(
    std::string_view name, const PlannerCommon& common) const {
  auto plugin = find(name);
  if (!plugin) return std::unexpected(plugin.error());
  return (*plugin)->make(common);
}

std::vector<std::string> GoalSelectorFactory::names() const {
  std::vector<std::string> out;
  for (const auto& p : plugins_) out.push_back(p.name());
  return out;
}

void add_builtin_goal_selectors(GoalSelectorFactory& factory) {
  factory.add(GoalSelectorPlugin::of<CsqmiSelectorOptions>(
      "csqmi", "CSQMI of simulated panoramas on the angle grid, over the free-space skeleton",
      CsqmiSelectorOptions::schema(),
      [](CsqmiSelectorOptions o,
         const PlannerCommon& common) -> PlannerResult<std::unique_ptr<GoalSelector>> {
        o.exclusion = common.exclusion;
        o.skeleton.clearance = common.clearance;
        o.csqmi.min_range = common.camera.depth_min;
        o.csqmi.max_range = common.camera.depth_max;
        o.capture_time = common.capture_time;
        auto s = CsqmiGoalSelector::create(o);
        if (!s) return std::unexpected(s.error());
        return std::unique_ptr<GoalSelector>(std::move(*s));
      }));
  factory.add(GoalSelectorPlugin::of<FrontierOptions>(
      "frontier", "The nearest frontier between free and unknown space", FrontierOptions::schema(),
      [](FrontierOptions o,
         const PlannerCommon& common) -> PlannerResult<std::unique_ptr<GoalSelector>> {
        o.exclusion = common.exclusion;
        o.view_distance = common.camera.depth_min;
        o.clearance = common.clearance;
        auto s = FrontierGoalSelector::create(o);
        if (!s) return std::unexpected(s.error());
        return std::unique_ptr<GoalSelector>(std::move(*s));
      }));
  factory.add(GoalSelectorPlugin::of<TeleopOptions>(
      "teleop",
      "A route over the whole building's map (the seed's teleoperation): the nearest unvisited "
      "waypoint, a panorama at each",
      TeleopOptions::schema(),
      [](TeleopOptions o,
         const PlannerCommon& common) -> PlannerResult<std::unique_ptr<GoalSelector>> {
        o.exclusion = common.exclusion;
        o.skeleton.clearance = common.clearance;
        auto s = TeleopGoalSelector::create(o);
        if (!s) return std::unexpected(s.error());
        return std::unique_ptr<GoalSelector>(std::move(*s));
      }));
  factory.add(GoalSelectorPlugin::of<NbvLinesOptions>(
      "nbv_lines", "Sampled views scored by the gaps between assumed wall lines they see",
      NbvLinesOptions::schema(), [](NbvLinesOptions o, const PlannerCommon& common) {
        o.sampling.exclusion = common.exclusion;
        o.sampling.clearance = common.clearance;
        o.lines.sensor_range = common.camera.depth_max;
        o.lines.free_threshold = o.sampling.free_threshold;
        o.lines.occupied_threshold = o.sampling.occupied_threshold;
        return make_nbv_lines(o);
      }));
}

GoalSelectorFactory builtin_goal_selectors() {
  GoalSelectorFactory f;
  add_builtin_goal_selectors(f);
  return f;
}

GoalSelectorRegistry::GoalSelectorRegistry() : factory_(builtin_goal_selectors()) {}

GoalSelectorRegistry& GoalSelectorRegistry::instance() {
  static GoalSelectorRegistry registry;
  return registry;
}

void GoalSelectorRegistry::add(GoalSelectorPlugin plugin) {
  const std::lock_guard lock(mutex_);
  factory_.add(std::move(plugin));
}

void GoalSelectorRegistry::extend(const std::function<void(GoalSelectorFactory&)>& extend) {
  const std::lock_guard lock(mutex_);
  extend(factory_);
}

PlannerResult<GoalSelectorPlugin> GoalSelectorRegistry::find(std::string_view name) const {
  const std::lock_guard lock(mutex_);
  auto p = factory_.find(name);
  if (!p) return std::unexpected(p.error());
  return **p;
}

std::vector<std::string> GoalSelectorRegistry::names() const {
  const std::lock_guard lock(mutex_);
  return factory_.names();
}

}  // namespace vantage::planner
