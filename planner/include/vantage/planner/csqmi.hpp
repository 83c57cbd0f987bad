#pragma once
// Cauchy-Schwarz quadratic mutual information (CSQMI) between a map and a simulated 360-degree
// panorama, the objective of the perspective-aware planner (Charrow et al. 2015; Mox et al.).
//
// A panorama is `beams` range beams evenly spread over 360 degrees in the grid frame (beam k at
// k * 2pi / beams, counter-clockwise from +x). Every cell a beam crosses reads its occupancy from
// the angle-grid bin of that beam's direction, so a wall seen from one side still looks unknown
// from the other side and scores information there.
//
// Per beam (Eq. 1-2 of the seed): the events are e_i "cell i is the first occupied cell" and e_0
// "no return", the reading of e_i is Gaussian around mu_i with std `sigma`, and
//   I = log2(sum_l w_l) + log2(prod_i q_i * S1) - 2 log2(S2),  q_i = o_i^2 + (1 - o_i)^2,
//   S1 = sum_jl p(e_j) p(e_l) g(mu_j - mu_l),  S2 = sum_jl p(e_j) w_l g(mu_j - mu_l),
//   w_l = p(e_l)^2 prod_{j>l} q_j,  w_0 = p(e_0)^2,  g(d) = exp(-d^2 / (4 sigma^2)).
// (The Gaussian's normalisation cancels between the three terms, so g(0) = 1.)
// Conventions of this implementation:
//  - mu_i is the range (metres from the sensor) at the middle of the beam's chord through cell i,
//    rounded to sigma / 16 (under 2 mm at the seed's sigma); ranges below `min_range` read 0,
//    the same as "no return" (mu_0 = 0): a depth camera returns nothing for either.
//  - The double sums keep only pairs with |mu_j - mu_l| <= window_sigmas * sqrt(2) * sigma, and
//    g comes from a table indexed by the rounded range difference.
//  - A beam ends where both the probability that it travels further and the weight the rest of
//    it carries in S2 fall below `beam_cutoff`: what remains is then (to that precision)
//    independent of the reading, and independent cells leave CSQMI unchanged.
//  - Beams are summed over an approximately independent subset (Eq. 3): a beam is skipped when
//    one of its cells has min(p(hit there | this beam), sum of p(hit there) over the beams
//    accepted so far) > independence_threshold, beams taken in increasing angle (the seed's rule).
//  - Cells beyond the grid read 0.5 (unknown). A bin at or below `free_log_odds` reads 0 and one
//    at or above `occupied_log_odds` reads 1: a mapper that clamps its log-odds (the angle grid
//    clamps at -2 / +3.5 by default) says with its bounds "as certain as I get", and without
//    this mapped space would keep scoring information for ever (p = 0.12 is far from known).
//    Set them to -inf / +inf to read every value as its probability.
//  Results are in bits.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/grid/grid_geometry.hpp>
#include <vantage/mapping/dense_angle_grid.hpp>
#include <vantage/planner/planner_error.hpp>

namespace vantage::planner {

struct CsqmiOptions {
  int beams = 180;                      ///< beams per panorama, evenly over 360 degrees
  double min_range = 0.45;              ///< metres; nearer hits read as "no return"
  double max_range = 5.0;               ///< metres
  double sigma = 0.03;                  ///< range noise std, metres
  double window_sigmas = 6.5;           ///< Gaussian window half-width, in units of sqrt(2) sigma
  bool independent_beams_only = true;   ///< sum only over an approximately independent subset
  double independence_threshold = 0.1;  ///< see the header comment
  double beam_cutoff = 1e-12;           ///< see the header comment; 0 = walk the whole range
  double free_log_odds = -2.0;          ///< log-odds read as certainly free (at or below)
  double occupied_log_odds = 3.5;       ///< log-odds read as certainly occupied (at or above)

  PlannerResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options above (parameters of a planner).
  static const options::Schema<CsqmiOptions>& schema();
};

/// One cell crossed by a beam: occupancy probability and range (metres from the sensor).
struct BeamCell {
  double occupancy = 0.5;
  double range = 0.0;
};

/// The CSQMI of beams and of whole panoramas. Immutable after creation; cheap to copy.
class CsqmiModel {
 public:
  static PlannerResult<CsqmiModel> create(const CsqmiOptions& options);

  const CsqmiOptions& options() const { return options_; }

  /// CSQMI of one beam, bits: cells nearest first (ranges non-decreasing), the Gaussian sums
  /// truncated to the window with the lookup table, the beam ended at `beam_cutoff`.
  double beam(std::span<const BeamCell> cells) const;
  /// The same beam by Eq. 1-2 literally: every pair of events, g by std::exp, every cell.
  double beam_all_pairs(std::span<const BeamCell> cells) const;

  /// CSQMI of a panorama captured at `position` (metres, grid frame), evaluated on its own:
  /// each beam walked through the grid, occupancies converted from log-odds as they are read,
  /// the independent subset tracked in a hash map. This is the seed's per-candidate procedure;
  /// CsqmiField computes the same values for cell centres much faster.
  double panorama(const mapping::DenseAngleGrid& grid, const Eigen::Vector2d& position) const;

  /// Range rounded to the model's quantum (sigma / 16), in quanta; 0 below min_range.
  std::int32_t range_ticks(double range) const;
  /// Largest tick difference inside the Gaussian window.
  std::int32_t window_ticks() const { return static_cast<std::int32_t>(gauss_.size()) - 1; }
  /// g(k * quantum) for k = 0..window_ticks().
  std::span<const double> gaussian_table() const { return gauss_; }
  /// Beam k's direction, radians in [0, 2pi).
  double beam_angle(int k) const;
  /// Occupancy probability the model reads for a log-odds value (rounded to float).
  float occupancy(float log_odds) const;

 private:
  explicit CsqmiModel(const CsqmiOptions& options);

  CsqmiOptions options_;
  double quantum_ = 0.0;
  std::vector<double> gauss_;
};

/// CSQMI at cell centres of one angle-grid snapshot, fast: occupancy probabilities of every bin
/// are computed once, the beams from a cell centre are walked once (the cells a beam crosses,
/// relative to its start cell, are the same for every cell centre) and replayed by offset, and
/// the independence bookkeeping lives in a flat array. Equal to CsqmiModel::panorama at the
/// cell centre up to floating-point rounding.
class CsqmiField {
 public:
  /// Evaluates cells inside `region_min`..`region_max` (inclusive cell indices, clamped to the
  /// grid); occupancies are prepared for that region plus the sensor range around it.
  static PlannerResult<CsqmiField> create(const CsqmiModel& model,
                                          const mapping::DenseAngleGrid& grid,
                                          grid::CellIndex region_min, grid::CellIndex region_max);
  /// The whole grid as the region.
  static PlannerResult<CsqmiField> create(const CsqmiModel& model,
                                          const mapping::DenseAngleGrid& grid);

  CsqmiField(CsqmiField&&) noexcept = default;
  CsqmiField& operator=(CsqmiField&&) noexcept = default;

  /// Prepares the field for another snapshot (or region), reusing the memory of the previous
  /// one. On failure the field is left as it was.
  PlannerResult<void> prepare(const mapping::DenseAngleGrid& grid, grid::CellIndex region_min,
                              grid::CellIndex region_max);

  /// CSQMI (bits) of a panorama at the centre of `cell`, which must lie in the region.
  double at(grid::CellIndex cell);
  bool in_region(grid::CellIndex cell) const;
  const grid::GridGeometry& geometry() const { return geometry_; }
  /// Panoramas evaluated so far.
  std::size_t evaluations() const { return evaluations_; }

 private:
  struct Ray {
    int bin = 0;
    std::vector<std::int32_t> offsets;  ///< linear offsets in the padded planes
    std::vector<std::int32_t> ticks;    ///< mu of each cell, in quanta
  };
  explicit CsqmiField(const CsqmiModel& model) : model_(model) {}

  CsqmiModel model_;
  grid::GridGeometry geometry_;
  grid::CellIndex region_min_, region_max_;
  grid::CellIndex plane_min_;  ///< grid cell of plane index (0, 0)
  int plane_width_ = 0, plane_height_ = 0;
  std::vector<std::vector<float>> occupancy_;  ///< per bin, padded plane
  std::vector<double> any_hit_;                ///< independence bookkeeping, padded plane
  std::vector<std::int32_t> touched_;
  std::vector<Ray> rays_;
  std::vector<double> event_p_, event_w_;  ///< per-beam scratch
  std::vector<std::int32_t> event_ticks_, event_cells_;
  std::size_t evaluations_ = 0;
};

}  // namespace vantage::planner
