#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include <vantage/base/options.hpp>
#include <vantage/perception/label_planners.hpp>

namespace vantage::perception {
namespace {

using planner::Candidate;
using planner::CandidateStatus;
using planner::GoalDecision;
using planner::GoalSelector;
using planner::PlannerError;
using planner::PlannerResult;
using planner::PlanningRequest;

PlannerResult<void> check_view(const ViewGainOptions& view) {
  if (auto ok = view.validate(); !ok) {
    return fail(PlannerError::kInvalidOptions, "label gain: {}", ok.error().message);
  }
  return {};
}

// nbv_combined: the label and the assumed-lines planners on the same samples, gains combined.
class CombinedSelector final : public GoalSelector {
 public:
  CombinedSelector(std::unique_ptr<GoalSelector> labels, std::unique_ptr<GoalSelector> lines,
                   const planner::SampledViewOptions& sampling, double label_weight,
                   double min_gain)
      : labels_(std::move(labels)),
        lines_(std::move(lines)),
        sampling_(sampling),
        label_weight_(label_weight),
        min_gain_(min_gain) {}

  std::string_view name() const override { return "nbv_combined"; }

  PlannerResult<GoalDecision> select(const PlanningRequest& request) override {
    auto by_labels = labels_->select(request);
    if (!by_labels) return std::unexpected(by_labels.error());
    auto by_lines = lines_->select(request);
    if (!by_lines) return std::unexpected(by_lines.error());
    if (by_labels->candidates.empty()) {
      GoalDecision d = std::move(*by_labels);
      d.planner = "nbv_combined";
      return d;
    }
    std::unordered_map<int, double> line_gain;
    for (const Candidate& c : by_lines->candidates) line_gain[c.group] = c.gain;
    std::vector<Candidate> candidates = std::move(by_labels->candidates);
    std::vector<double> labels(candidates.size()), lines(candidates.size());
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      labels[i] = candidates[i].gain;
      const auto it = line_gain.find(candidates[i].group);
      lines[i] = it == line_gain.end() ? 0.0 : it->second;
    }
    const std::vector<double> combined = combined_gains(labels, lines, label_weight_);
    const Eigen::Vector2d robot = request.robot.translation();
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      Candidate& c = candidates[i];
      c.gain = combined[i];
      c.score =
          planner::nbv_score(c.gain, (c.position - robot).norm(),
                             angle_diff(c.yaw, request.robot.yaw), sampling_.c1, sampling_.c2);
      if (c.status == CandidateStatus::kLowGain) c.status = CandidateStatus::kEligible;
    }
    GoalDecision d = planner::finish_decision("nbv_combined", std::move(candidates), min_gain_);
    d.metrics = std::move(by_labels->metrics);
    for (auto& [key, value] : by_lines->metrics) {
      if (key.starts_with("assumed_lines.")) d.metrics.emplace_back(std::move(key), value);
    }
    const auto max_of = [](const std::vector<double>& v) {
      return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
    };
    d.metrics.emplace_back("max_label_gain", max_of(labels));
    d.metrics.emplace_back("max_line_gain", max_of(lines));
    return d;
  }

 private:
  std::unique_ptr<GoalSelector> labels_;
  std::unique_ptr<GoalSelector> lines_;
  planner::SampledViewOptions sampling_;
  double label_weight_;
  double min_gain_;
};

}  // namespace

const options::Schema<LabelPlannerOptions>& LabelPlannerOptions::schema() {
  using O = LabelPlannerOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    o.nest("view", &O::view, ViewGainOptions::schema())
        .without("view.min_range")  // the camera's depth range, shared by every planner
        .without("view.max_range")
        .add("labels_min_gain", &O::labels_min_gain, {0.0, std::numeric_limits<double>::max()},
             "m^2", "nbv_labels stops when no view sees more label-uncertain area than this")
        .add("label_weight", &O::label_weight, {0.0, 1.0}, "",
             "nbv_combined: weight of the label term (1 - it: the assumed lines')")
        .add("combined_min_gain", &O::combined_min_gain, {0.0, 1.0}, "",
             "nbv_combined stops below this combined (normalised) gain");
    return o;
  }();
  return s;
}

PlannerResult<void> LabelPlannerOptions::validate() const {
  if (auto e = schema().check_fields(*this)) return fail(PlannerError::kInvalidOptions, "{}", *e);
  return check_view(view);
}

PlannerResult<std::unique_ptr<LabelUncertaintyGain>> LabelUncertaintyGain::create(
    const ViewGainOptions& options) {
  if (auto ok = check_view(options); !ok) return std::unexpected(ok.error());
  return std::unique_ptr<LabelUncertaintyGain>(new LabelUncertaintyGain(options));
}

PlannerResult<void> LabelUncertaintyGain::prepare(const PlanningRequest& request) {
  if (auto ok = planner::check_request(request, false); !ok) return ok;
  map_ = request.map;
  had_labels_ = request.label_uncertainty != nullptr;
  if (had_labels_) {
    const grid::OccupancyGrid& percent = *request.label_uncertainty;
    if (percent.cells.size() != percent.geometry.cell_count()) {
      return fail(PlannerError::kInvalidInput, "label uncertainty grid of {}x{} holds {} values",
                  percent.geometry.width, percent.geometry.height, percent.cells.size());
    }
    uncertainty_ = uncertainty_from_grid(percent, map_->geometry);
  } else {
    uncertainty_.geometry = map_->geometry;
    uncertainty_.values.assign(map_->geometry.cell_count(), 1.0f);
  }
  return {};
}

double LabelUncertaintyGain::gain(const Eigen::Vector2d& position, double yaw) const {
  if (map_ == nullptr) return 0.0;
  return label_information_gain(Pose2{position.x(), position.y(), yaw}, uncertainty_, *map_,
                                options_);
}

std::vector<std::pair<std::string, double>> LabelUncertaintyGain::metrics() const {
  double sum = 0.0;
  std::size_t unseen = 0;
  for (const float v : uncertainty_.values) {
    sum += v;
    if (v >= 1.0f) ++unseen;
  }
  const double n = std::max<std::size_t>(1, uncertainty_.values.size());
  return {{"label_map", had_labels_ ? 1.0 : 0.0},
          {"mean_uncertainty", sum / n},
          {"unseen_fraction", static_cast<double>(unseen) / n}};
}

PlannerResult<std::unique_ptr<GoalSelector>> make_nbv_labels(
    const planner::SampledViewOptions& sampling, const LabelPlannerOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  auto gain = LabelUncertaintyGain::create(options.view);
  if (!gain) return std::unexpected(gain.error());
  planner::SampledViewOptions s = sampling;
  s.min_gain = options.labels_min_gain;
  std::vector<planner::WeightedGain> gains;
  gains.push_back({std::move(*gain), 1.0});
  auto selector = planner::SampledViewSelector::create("nbv_labels", s, std::move(gains));
  if (!selector) return std::unexpected(selector.error());
  return std::unique_ptr<GoalSelector>(std::move(*selector));
}

PlannerResult<std::unique_ptr<GoalSelector>> make_nbv_combined(
    const planner::NbvLinesOptions& lines, const LabelPlannerOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  // Both halves keep every candidate (min_gain 0); the combined gain is thresholded.
  planner::SampledViewOptions sampling = lines.sampling;
  sampling.min_gain = 0.0;
  LabelPlannerOptions label_half = options;
  label_half.labels_min_gain = 0.0;
  auto labels = make_nbv_labels(sampling, label_half);
  if (!labels) return std::unexpected(labels.error());
  planner::NbvLinesOptions line_half = lines;
  line_half.sampling = sampling;
  auto line_selector = planner::make_nbv_lines(line_half);
  if (!line_selector) return std::unexpected(line_selector.error());
  return std::unique_ptr<GoalSelector>(
      new CombinedSelector(std::move(*labels), std::move(*line_selector), sampling,
                           options.label_weight, options.combined_min_gain));
}

const options::Schema<NbvLabelsOptions>& NbvLabelsOptions::schema() {
  using O = NbvLabelsOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    // The sampler's min_gain is labels_min_gain, its clearance PlannerCommon's; nbv_combined's
    // options are not used.
    o.nest("", &O::sampling, planner::SampledViewOptions::schema())
        .without("min_gain")
        .without("clearance")
        .nest("", &O::labels, LabelPlannerOptions::schema())
        .without("label_weight")
        .without("combined_min_gain");
    return o;
  }();
  return s;
}

const options::Schema<NbvCombinedOptions>& NbvCombinedOptions::schema() {
  using O = NbvCombinedOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    // The sampler's min_gain is combined_min_gain; the label half keeps every candidate.
    o.nest("", &O::lines, planner::NbvLinesOptions::schema())
        .without("min_gain")
        .nest("", &O::labels, LabelPlannerOptions::schema())
        .without("labels_min_gain");
    return o;
  }();
  return s;
}

namespace {

void add_nbv_labels(planner::GoalSelectorFactory& factory) {
  factory.add(planner::GoalSelectorPlugin::of<NbvLabelsOptions>(
      "nbv_labels",
      "Sampled views scored with the label information gain: the label-uncertain area a "
      "panorama from the view would see",
      NbvLabelsOptions::schema(), [](NbvLabelsOptions o, const planner::PlannerCommon& common) {
        o.sampling.exclusion = common.exclusion;
        o.sampling.clearance = common.clearance;
        o.labels.view.min_range = common.camera.depth_min;
        o.labels.view.max_range = common.camera.depth_max;
        return make_nbv_labels(o.sampling, o.labels);
      }));
}

void add_nbv_combined(planner::GoalSelectorFactory& factory) {
  factory.add(planner::GoalSelectorPlugin::of<NbvCombinedOptions>(
      "nbv_combined",
      "Sampled views scored with the weighted sum of the label gain and the assumed-lines gain, "
      "each normalised by its maximum",
      NbvCombinedOptions::schema(), [](NbvCombinedOptions o, const planner::PlannerCommon& common) {
        o.lines.sampling.exclusion = common.exclusion;
        o.lines.sampling.clearance = common.clearance;
        // The assumed lines read the map with the sampler's thresholds (as nbv_lines does).
        o.lines.lines.free_threshold = o.lines.sampling.free_threshold;
        o.lines.lines.occupied_threshold = o.lines.sampling.occupied_threshold;
        o.lines.lines.sensor_range = common.camera.depth_max;
        o.labels.view.min_range = common.camera.depth_min;
        o.labels.view.max_range = common.camera.depth_max;
        return make_nbv_combined(o.lines, o.labels);
      }));
}

}  // namespace

void add_label_planners(planner::GoalSelectorFactory& factory) {
  add_nbv_labels(factory);
  add_nbv_combined(factory);
}

}  // namespace vantage::perception

VANTAGE_REGISTER_GOAL_SELECTORS(vantage::perception::add_label_planners)
