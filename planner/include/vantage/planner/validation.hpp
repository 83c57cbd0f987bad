#pragma once
// Validation of the skeleton search against the exhaustive one (Mox et al., Section II-C: "the
// skeleton max rarely strays more than a fraction of a meter away from the true max"): CSQMI at
// every free cell against the goal the CSQMI selector picks on the skeleton, for one planning
// request. Run it on every step of a recorded exploration and count how often the distance is
// under 0.5 m and at what fraction of the value.

#include <cstddef>

#include <Eigen/Core>

#include <vantage/planner/csqmi_selector.hpp>

namespace vantage::planner {

struct ValidationOptions {
  /// Evaluate every stride-th cell along x and y of the free space (1 = every cell).
  int stride = 1;
  /// Free space = the cleared region connected to the robot (where the robot can stand); false:
  /// every free cell of the map (0 <= value <= the skeleton's free threshold).
  bool reachable_only = true;
};

struct SkeletonValidation {
  Eigen::Vector2d free_space_best{0.0, 0.0};  ///< the exhaustive maximum, metres
  double free_space_bits = 0.0;
  Eigen::Vector2d skeleton_best{0.0, 0.0};  ///< every skeleton cell evaluated
  double skeleton_bits = 0.0;
  Eigen::Vector2d chosen{0.0, 0.0};  ///< the selector's most informative candidate
  double chosen_bits = 0.0;
  double distance = 0.0;        ///< |chosen - free_space_best|, metres
  double value_fraction = 0.0;  ///< chosen_bits / free_space_bits (1 when both are 0)
  std::size_t cells_evaluated = 0;
  bool has_choice = false;  ///< false when the selector produced no candidate
};

PlannerResult<SkeletonValidation> validate_skeleton_choice(
    const CsqmiSelectorOptions& options, const PlanningRequest& request,
    const ValidationOptions& validation = {});

}  // namespace vantage::planner
