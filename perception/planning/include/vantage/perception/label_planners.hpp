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
// Plugins: the library is a goal-selector plugin of the planner (planner/planners.hpp). Loaded,
// it adds both to planner::GoalSelectorRegistry (VANTAGE_REGISTER_GOAL_SELECTORS), and the build
// lists them in <libdir>/vantage_perception_planning.planners, so the exploration manager finds
// and opens it by planner name. Each declares its own options, bound by the manager under
// "<name>.": the sampled-view options it uses (nbv_combined also the assumed lines) and the
// label options (LabelPlannerOptions); clearance and exclusion come from PlannerCommon.
// add_label_planners() adds the same plugins to any factory.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <vantage/base/options_fwd.hpp>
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

  /// The ranges of schema(), then the label gain's own checks (min_range < max_range, ...).
  planner::PlannerResult<void> validate() const;
  /// "view.*" (the ViewGainOptions), labels_min_gain, label_weight, combined_min_gain.
  static const options::Schema<LabelPlannerOptions>& schema();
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

/// The options of the nbv_labels plugin.
struct NbvLabelsOptions {
  /// The sampler (its min_gain is labels.labels_min_gain; clearance and exclusion come from
  /// PlannerCommon).
  planner::SampledViewOptions sampling;
  LabelPlannerOptions labels;

  /// The sampler's options flat but min_gain and clearance, the label gain's "view.*",
  /// labels_min_gain.
  static const options::Schema<NbvLabelsOptions>& schema();
};

/// The options of the nbv_combined plugin.
struct NbvCombinedOptions {
  /// The samples and the assumed lines (the sampler's min_gain is labels.combined_min_gain).
  planner::NbvLinesOptions lines;
  LabelPlannerOptions labels;

  /// The nbv_lines options but min_gain, the label gain's "view.*", label_weight,
  /// combined_min_gain.
  static const options::Schema<NbvCombinedOptions>& schema();
};

/// Adds the plugins nbv_labels (options NbvLabelsOptions) and nbv_combined (options
/// NbvCombinedOptions) to `factory`, their defaults those of the option structs; options
/// outside their ranges or inconsistent make a plugin's make() fail with kInvalidOptions.
void add_label_planners(planner::GoalSelectorFactory& factory);

}  // namespace vantage::perception
