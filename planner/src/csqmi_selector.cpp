#include <algorithm>
#include <cmath>
#include <limits>

#include <vantage/base/options.hpp>
#include <vantage/planner/csqmi_selector.hpp>
#include <vantage/planner/grid_search.hpp>

namespace vantage::planner {

const options::Schema<CsqmiSelectorOptions>& CsqmiSelectorOptions::schema() {
  static const options::Schema<CsqmiSelectorOptions> s = [] {
    options::Schema<CsqmiSelectorOptions> o;
    o.add("candidate_spacing", &CsqmiSelectorOptions::candidate_spacing, {0.0, 10.0}, "m",
          "Distance along a skeleton segment between first-pass evaluations (0 = all)")
        .add("min_information", &CsqmiSelectorOptions::min_information, {0.0, 1e9}, "bits",
             "A goal below this ends the mission")
        .add("travel_weight", &CsqmiSelectorOptions::travel_weight, {0.0, 100.0}, "1/m",
             "The score is multiplied by exp(-travel_weight * travel)")
        .add("score", &CsqmiSelectorOptions::score,
             "rate: bits per second of mission time (information / (capture_time + travel / "
             "travel_speed)); information: bits alone, as the seed",
             {"rate", "information"})
        .add("travel_speed", &CsqmiSelectorOptions::travel_speed,
             {.min = 0.0, .max = 10.0, .min_exclusive = true}, "m/s",
             "Average speed of travel, for the rate score")
        .nest("", &CsqmiSelectorOptions::csqmi, CsqmiOptions::schema())
        .without("min_range")  // the camera's depth range, shared by every planner
        .without("max_range")
        .nest("", &CsqmiSelectorOptions::skeleton, SkeletonOptions::schema())
        .without("clearance")  // the robot's radius, shared by every planner (PlannerCommon)
        .nest("", &CsqmiSelectorOptions::partition, PartitionOptions::schema())
        .check_with([](const CsqmiSelectorOptions& v) { return v.validate(); });
    return o;
  }();
  return s;
}

PlannerResult<void> CsqmiSelectorOptions::validate() const {
  if (auto e = schema().check_fields(*this))
    return fail(PlannerError::kInvalidOptions, "csqmi.{}", *e);
  if (!(capture_time > 0.0)) {
    return fail(PlannerError::kInvalidOptions, "csqmi.capture_time must be positive, got {}",
                capture_time);
  }
  if (auto ok = csqmi.validate(); !ok) return ok;
  if (auto ok = skeleton.validate(); !ok) return ok;
  if (auto ok = partition.validate(); !ok) return ok;
  return exclusion.validate();
}

std::vector<SegmentMaximum> segment_maxima(const SkeletonPartition& partition, CsqmiField& field,
                                           double candidate_spacing,
                                           const std::function<bool(grid::CellIndex)>& excluded) {
  const grid::GridGeometry& g = field.geometry();
  const int stride =
      candidate_spacing <= 0.0
          ? 1
          : std::max(1, static_cast<int>(std::lround(candidate_spacing / g.resolution)));
  std::vector<std::int32_t> index(g.cell_count(), -1);
  std::vector<SegmentMaximum> out;
  std::vector<double> value;
  std::vector<std::uint8_t> admissible;
  std::vector<std::int32_t> stamp, frontier, next;
  for (std::size_t s = 0; s < partition.segments.size(); ++s) {
    const SkeletonSegment& seg = partition.segments[s];
    const std::size_t n = seg.cells.size();
    for (std::size_t i = 0; i < n; ++i) {
      index[g.linear(seg.cells[i])] = static_cast<std::int32_t>(i);
    }
    value.assign(n, std::numeric_limits<double>::quiet_NaN());
    admissible.assign(n, 1);
    if (excluded) {
      for (std::size_t i = 0; i < n; ++i) admissible[i] = excluded(seg.cells[i]) ? 0 : 1;
    }
    std::size_t evaluations = 0;
    const auto eval = [&](std::size_t i) {
      if (std::isnan(value[i])) {
        value[i] = field.at(seg.cells[i]);
        ++evaluations;
      }
      return value[i];
    };
    std::int64_t best = -1;
    const auto consider = [&](std::size_t i) {
      if (admissible[i] == 0) return;
      if (eval(i) > (best < 0 ? -1.0 : value[static_cast<std::size_t>(best)])) {
        best = static_cast<std::int64_t>(i);
      }
    };
    for (std::size_t i = 0; i < n; ++i) {
      if (seg.hops[i] % stride == 0) consider(i);
    }
    if (best < 0) {
      for (std::size_t i = 0; i < n; ++i) consider(i);
    }
    if (best < 0) {
      for (const grid::CellIndex& c : seg.cells) index[g.linear(c)] = -1;
      continue;
    }
    // Climb: evaluate everything within one stride of the best until it stops moving.
    stamp.assign(n, -1);
    for (int round = 0; stride > 1 && round < static_cast<int>(n); ++round) {
      const std::int64_t start = best;
      frontier.assign(1, static_cast<std::int32_t>(start));
      stamp[static_cast<std::size_t>(start)] = round;
      for (int hop = 0; hop < stride && !frontier.empty(); ++hop) {
        next.clear();
        for (const std::int32_t i : frontier) {
          const grid::CellIndex c = seg.cells[static_cast<std::size_t>(i)];
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              const grid::CellIndex q{c.x + dx, c.y + dy};
              if ((dx == 0 && dy == 0) || !g.contains(q)) continue;
              const std::int32_t j = index[g.linear(q)];
              if (j < 0 || stamp[static_cast<std::size_t>(j)] == round) continue;
              stamp[static_cast<std::size_t>(j)] = round;
              next.push_back(j);
              consider(static_cast<std::size_t>(j));
            }
          }
        }
        frontier.swap(next);
      }
      if (best == start) break;
    }
    out.push_back({static_cast<int>(s), seg.cells[static_cast<std::size_t>(best)],
                   value[static_cast<std::size_t>(best)], evaluations});
    for (const grid::CellIndex& c : seg.cells) index[g.linear(c)] = -1;
  }
  return out;
}

PlannerResult<std::unique_ptr<CsqmiGoalSelector>> CsqmiGoalSelector::create(
    const CsqmiSelectorOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  auto model = CsqmiModel::create(options.csqmi);
  if (!model) return std::unexpected(model.error());
  auto builder = SkeletonBuilder::create(options.skeleton);
  if (!builder) return std::unexpected(builder.error());
  return std::unique_ptr<CsqmiGoalSelector>(
      new CsqmiGoalSelector(options, std::move(*model), std::move(*builder)));
}

PlannerResult<GoalDecision> CsqmiGoalSelector::select(const PlanningRequest& request) {
  if (auto ok = check_request(request, true); !ok) return std::unexpected(ok.error());
  const grid::GridGeometry& g = request.map->geometry;
  const Eigen::Vector2d robot = request.robot.translation();
  skeleton_ = builder_.build(*request.map, robot);
  partition_ = partition_skeleton(skeleton_, request.captures, options_.partition);
  if (!skeleton_.start) {
    GoalDecision d = finish_decision("csqmi", {}, options_.min_information);
    d.outcome = SelectionOutcome::kNoFreeSpace;
    d.reason = "the robot is not in or near free space with clearance";
    return d;
  }
  std::vector<Candidate> candidates;
  std::size_t evaluations = 0;
  if (!skeleton_.cells.empty()) {
    grid::CellIndex lo = skeleton_.cells.front(), hi = lo;
    for (const grid::CellIndex& c : skeleton_.cells) {
      lo = {std::min(lo.x, c.x), std::min(lo.y, c.y)};
      hi = {std::max(hi.x, c.x), std::max(hi.y, c.y)};
    }
    if (field_) {
      if (auto ok = field_->prepare(*request.angle_grid, lo, hi); !ok) {
        return std::unexpected(ok.error());
      }
    } else {
      auto created = CsqmiField::create(model_, *request.angle_grid, lo, hi);
      if (!created) return std::unexpected(created.error());
      field_.emplace(std::move(*created));
    }
    CsqmiField* field = &*field_;
    const auto excluded = [&](grid::CellIndex c) {
      return exclusion_status(request, g.center(c), options_.exclusion) !=
             CandidateStatus::kEligible;
    };
    const std::vector<SegmentMaximum> maxima =
        segment_maxima(partition_, *field, options_.candidate_spacing, excluded);
    evaluations = field->evaluations();
    std::vector<grid::CellIndex> targets;
    for (const SegmentMaximum& m : maxima) targets.push_back(m.cell);
    const std::vector<float> travel = path_lengths(g, skeleton_.region, *skeleton_.start, targets);
    for (const SegmentMaximum& m : maxima) {
      Candidate c;
      c.position = g.center(m.cell);
      const Eigen::Vector2d to = c.position - robot;
      c.yaw = to.squaredNorm() > 0.0 ? std::atan2(to.y(), to.x()) : request.robot.yaw;
      c.gain = m.information;
      c.travel = travel[g.linear(m.cell)];
      c.group = m.segment;
      if (!std::isfinite(c.travel)) {
        c.status = CandidateStatus::kUnreachable;
        c.score = 0.0;
      } else {
        c.score = c.gain * std::exp(-options_.travel_weight * c.travel);
        if (options_.score == "rate") {
          c.score /= options_.capture_time + c.travel / options_.travel_speed;
        }
      }
      candidates.push_back(c);
    }
  }
  GoalDecision d = finish_decision("csqmi", std::move(candidates), options_.min_information);
  d.metrics = {{"skeleton_cells", static_cast<double>(skeleton_.cells.size())},
               {"segments", static_cast<double>(partition_.segments.size())},
               {"cuts", static_cast<double>(partition_.cuts.size())},
               {"panoramas_evaluated", static_cast<double>(evaluations)}};
  if (skeleton_.cells.empty()) d.reason = "the free region has no skeleton";
  return d;
}

}  // namespace vantage::planner
