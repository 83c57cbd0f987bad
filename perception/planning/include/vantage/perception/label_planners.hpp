#pragma once
// The object-map planners of the object-discovery seed (Section 3.4.2), as goal selectors of
// the planner (planner/goal_selector.hpp, nbv_lines.hpp):
//
//  - nbv_labels: Surmann-style sampled views (SampledViewSelector) scored with the label
//    information gain, the label-uncertain area (m^2) a panorama from the candidate would see
//    (label_uncertainty.hpp); space the camera never saw counts as maximally uncertain.
//  - nbv_combined: the same samples scored with the weighted sum of both gains, each normalised
//    by its maximum over the candidates (combined_gains(): label_weight * L / max L +
//    (1 - label_weight) * N / max N, dimensionless in [0, 1]). The label and the assumed-lines
//    planners run on the same request with the same sampler seed, so they draw the same samples;
//    candidates are paired by sample (Candidate::group). With sampling.headings > 1 a candidate
//    keeps the heading the label gain preferred.
// Both trade the gain against travel as nbv_lines does: S = gain * exp(-c1 d) * exp(-c2 |turn|).
//
// The label uncertainty comes with the request (PlanningRequest::label_uncertainty, percent,
// as the fusion publishes it on /label_uncertainty); without it every cell counts as unseen.
//
// Registration: add_label_planners() adds both to a GoalSelectorFactory (after
// builtin_goal_selectors()); register_label_planners() adds them to the process-wide
// planner::GoalSelectorRegistry, from which the exploration manager component makes the
// selector its `planner` parameter names: a program calls it once before it loads that
// component. They read the shared sampled-view options of nbv_lines (GoalSelectorOptions::
// nbv_lines: sampling, and for nbv_combined the assumed lines) with their own gain thresholds.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <vantage/perception/label_uncertainty.hpp>
#include <vantage/planner/goal_selector.hpp>
#include <vantage/planner/nbv_lines.hpp>
#include <vantage/planner/planners.hpp>

namespace vantage::perception {

struct LabelPlannerOptions {
  ViewGainOptions view;             ///< the label gain's rays (a panorama: hfov 2 pi, Xtion range)
  double labels_min_gain = 0.5;     ///< m^2; nbv_labels stops below this gain
  double label_weight = 0.5;        ///< nbv_combined: weight of the label term, [0, 1]
  double combined_min_gain = 0.02;  ///< nbv_combined stops below this (dimensionless) gain

  planner::PlannerResult<void> validate() const;
};

/// The label information gain as a planner ViewGain (prepare() resamples the request's label
/// uncertainty onto its map).
class LabelUncertaintyGain final : public planner::ViewGain {
 public:
  static planner::PlannerResult<std::unique_ptr<LabelUncertaintyGain>> create(
      const ViewGainOptions& options);

  std::string_view name() const override { return "label_uncertainty"; }
  planner::PlannerResult<void> prepare(const planner::PlanningRequest& request) override;
  double gain(const Eigen::Vector2d& position, double yaw) const override;
  std::vector<std::pair<std::string, double>> metrics() const override;

  /// The uncertainty of the last prepare(), on the request's map geometry.
  const LabelUncertaintyMap& uncertainty() const { return uncertainty_; }

 private:
  explicit LabelUncertaintyGain(const ViewGainOptions& options) : options_(options) {}
  ViewGainOptions options_;
  const grid::OccupancyGrid* map_ = nullptr;
  LabelUncertaintyMap uncertainty_;
  bool had_labels_ = false;
};

/// nbv_labels with the given sampling (its min_gain replaced by labels_min_gain).
planner::PlannerResult<std::unique_ptr<planner::GoalSelector>> make_nbv_labels(
    const planner::SampledViewOptions& sampling, const LabelPlannerOptions& options);

/// nbv_combined with the given sampling and assumed lines (min_gain: combined_min_gain).
planner::PlannerResult<std::unique_ptr<planner::GoalSelector>> make_nbv_combined(
    const planner::NbvLinesOptions& lines, const LabelPlannerOptions& options);

/// Registers "nbv_labels" and "nbv_combined" in `factory` (options are validated when a
/// selector is made: an invalid set makes make() fail with kInvalidOptions).
void add_label_planners(planner::GoalSelectorFactory& factory, const LabelPlannerOptions& options);

/// add_label_planners() on planner::GoalSelectorRegistry::instance() (replacing an earlier
/// registration); fails with kInvalidOptions, registering nothing, when `options` are invalid.
planner::PlannerResult<void> register_label_planners(const LabelPlannerOptions& options = {});

}  // namespace vantage::perception
