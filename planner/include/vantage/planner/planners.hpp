#pragma once
// Goal selectors as plugins: each registers a name, the options it declares itself (a schema,
// bound by the exploration manager under "<name>." for the chosen planner only) and a maker.
// The planner module registers csqmi, frontier, teleop and nbv_lines; another module registers
// its own from a plugin library (the build lists their names in <library>.planners, see
// vantage/plugin_index.hpp in the framework), e.g. object-map planners:
//
//   VANTAGE_REGISTER_GOAL_SELECTORS(add_label_planners)
//
// where add_label_planners(GoalSelectorFactory&) adds its plugins.

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <vantage/base/depth_camera.hpp>
#include <vantage/base/options.hpp>
#include <vantage/planner/csqmi_selector.hpp>
#include <vantage/planner/frontier.hpp>
#include <vantage/planner/goal_selector.hpp>
#include <vantage/planner/nbv_lines.hpp>
#include <vantage/planner/teleop.hpp>

namespace vantage::planner {

/// What every planner shares, set by the exploration manager from its own options.
struct PlannerCommon {
  ExclusionOptions exclusion;
  double clearance = 0.2;  ///< metres goals keep from non-free cells (the robot's radius)
  /// The camera whose panoramas the planners predict: its depth range is their sensor range.
  DepthCameraSpec camera;
  /// Seconds one panorama takes (the turn and the wait for the map), for scores per second.
  double capture_time = 30.0;
};

struct NbvLinesOptions {
  SampledViewOptions sampling;
  AssumedLinesOptions lines;

  PlannerResult<void> validate() const;
  /// The sampler's options flat (its clearance and exclusion come from PlannerCommon), the
  /// assumed lines' beside them (their sensor range is the camera's depth_max, from
  /// PlannerCommon); the lines read the map with the sampler's thresholds.
  static const options::Schema<NbvLinesOptions>& schema();
};

/// The nbv_lines planner: sampled views scored with the assumed-lines gain.
PlannerResult<std::unique_ptr<GoalSelector>> make_nbv_lines(const NbvLinesOptions& options);

/// One planner: its name, its options and how to make it.
class GoalSelectorPlugin {
 public:
  using Maker = std::function<PlannerResult<std::unique_ptr<GoalSelector>>(
      const options::OptionSet&, const PlannerCommon&)>;

  GoalSelectorPlugin(std::string name, std::string description, options::OptionSet defaults,
                     Maker maker);
  /// A plugin whose options are an O described by `schema` (defaults: O{}); `make` gets a copy
  /// of them to complete with the PlannerCommon part.
  template <typename O>
  static GoalSelectorPlugin of(
      std::string name, std::string description, const options::Schema<O>& schema,
      std::function<PlannerResult<std::unique_ptr<GoalSelector>>(O, const PlannerCommon&)> make) {
    return GoalSelectorPlugin(
        std::move(name), std::move(description), options::OptionSet::of(schema, O{}),
        [make = std::move(make)](const options::OptionSet& o, const PlannerCommon& common) {
          return make(o.as<O>(), common);
        });
  }

  const std::string& name() const { return name_; }
  const std::string& description() const { return description_; }
  /// A fresh copy of the planner's options with their defaults.
  options::OptionSet default_options() const { return defaults_.clone(); }
  /// Makes the planner; options outside their ranges or inconsistent fail with kInvalidOptions.
  PlannerResult<std::unique_ptr<GoalSelector>> make(const options::OptionSet& options,
                                                    const PlannerCommon& common = {}) const;
  /// Makes it with the default options.
  PlannerResult<std::unique_ptr<GoalSelector>> make(const PlannerCommon& common = {}) const {
    return make(defaults_, common);
  }

 private:
  std::string name_;
  std::string description_;
  options::OptionSet defaults_;
  Maker maker_;
};

/// Planners by name.
class GoalSelectorFactory {
 public:
  /// Registers (or replaces) the plugin of its name.
  void add(GoalSelectorPlugin plugin);
  /// The plugin of `name`, or kUnknownPlanner naming the known ones.
  PlannerResult<const GoalSelectorPlugin*> find(std::string_view name) const;
  /// find(name) then make() with its default options.
  PlannerResult<std::unique_ptr<GoalSelector>> make(std::string_view name,
                                                    const PlannerCommon& common = {}) const;
  std::vector<std::string> names() const;

 private:
  std::vector<GoalSelectorPlugin> plugins_;
};

/// csqmi, frontier, teleop and nbv_lines.
void add_builtin_goal_selectors(GoalSelectorFactory& factory);
/// A factory holding csqmi, frontier and nbv_lines.
GoalSelectorFactory builtin_goal_selectors();

/// The planners of the process: the built-in ones and those that libraries opened in it
/// registered. Thread safe.
class GoalSelectorRegistry {
 public:
  static GoalSelectorRegistry& instance();
  void add(GoalSelectorPlugin plugin);
  /// Runs `extend` on the registry's factory (for functions that add to a factory).
  void extend(const std::function<void(GoalSelectorFactory&)>& extend);
  /// A copy of the plugin of `name`.
  PlannerResult<GoalSelectorPlugin> find(std::string_view name) const;
  std::vector<std::string> names() const;

 private:
  GoalSelectorRegistry();
  mutable std::mutex mutex_;
  GoalSelectorFactory factory_;
};

}  // namespace vantage::planner

/// Registers a library's planners when it is loaded: `fn` is a void(GoalSelectorFactory&).
#define VANTAGE_REGISTER_GOAL_SELECTORS(fn)                             \
  namespace {                                                           \
  [[maybe_unused]] const bool vantage_goal_selectors_registered_ = [] { \
    ::vantage::planner::GoalSelectorRegistry::instance().extend(        \
        [](::vantage::planner::GoalSelectorFactory& f) { fn(f); });     \
    return true;                                                        \
  }();                                                                  \
  }
