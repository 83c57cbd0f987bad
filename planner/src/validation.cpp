#include <algorithm>

#include <vantage/planner/validation.hpp>

namespace vantage::planner {

PlannerResult<SkeletonValidation> validate_skeleton_choice(const CsqmiSelectorOptions& options,
                                                           const PlanningRequest& request,
                                                           const ValidationOptions& validation) {
  if (validation.stride < 1) {
    return fail(PlannerError::kInvalidOptions, "validation.stride must be >= 1, got {}",
                validation.stride);
  }
  auto selector = CsqmiGoalSelector::create(options);
  if (!selector) return std::unexpected(selector.error());
  auto decision = (*selector)->select(request);
  if (!decision) return std::unexpected(decision.error());
  const grid::OccupancyGrid& map = *request.map;
  const grid::GridGeometry& g = map.geometry;
  const Skeleton& skeleton = (*selector)->last_skeleton();

  SkeletonValidation out;
  for (const Candidate& c : decision->candidates) {
    if (!out.has_choice || c.gain > out.chosen_bits) {
      out.has_choice = true;
      out.chosen = c.position;
      out.chosen_bits = c.gain;
    }
  }
  auto field = CsqmiField::create((*selector)->model(), *request.angle_grid);
  if (!field) return std::unexpected(field.error());
  out.free_space_bits = -1.0;
  for (int y = 0; y < g.height; y += validation.stride) {
    for (int x = 0; x < g.width; x += validation.stride) {
      const grid::CellIndex c{x, y};
      const bool candidate = validation.reachable_only
                                 ? skeleton.in_region(c)
                                 : (map.at(c) >= 0 && map.at(c) <= options.skeleton.free_threshold);
      if (!candidate) continue;
      const double bits = field->at(c);
      ++out.cells_evaluated;
      if (bits > out.free_space_bits) {
        out.free_space_bits = bits;
        out.free_space_best = g.center(c);
      }
    }
  }
  out.skeleton_bits = -1.0;
  for (const grid::CellIndex& c : skeleton.cells) {
    const double bits = field->at(c);
    if (bits > out.skeleton_bits) {
      out.skeleton_bits = bits;
      out.skeleton_best = g.center(c);
    }
  }
  out.free_space_bits = std::max(out.free_space_bits, 0.0);
  out.skeleton_bits = std::max(out.skeleton_bits, 0.0);
  if (out.has_choice) {
    out.distance = (out.chosen - out.free_space_best).norm();
    out.value_fraction = out.free_space_bits > 0.0 ? out.chosen_bits / out.free_space_bits : 1.0;
  }
  return out;
}

}  // namespace vantage::planner
