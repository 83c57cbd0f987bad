#pragma once
// Particle weights and resampling: weights from accumulated log-likelihoods, the effective
// sample size, and low-variance (systematic) resampling.

#include <cstddef>
#include <random>
#include <span>
#include <vector>

namespace vantage::slam {

/// Normalised weights w_i proportional to exp(gain * (log_weights_i - max)); sums to one.
std::vector<double> normalized_weights(std::span<const double> log_weights, double gain);

/// Effective sample size 1 / sum w_i^2 of normalised weights.
double effective_sample_size(std::span<const double> weights);

/// Low-variance (systematic) resampling: one uniform offset r in [0, 1/n) and the n points
/// r + k / n on the cumulative weights. Returns n indices in ascending order; a particle of
/// weight w is drawn floor(n w) or ceil(n w) times.
std::vector<std::size_t> systematic_resample(std::span<const double> weights, std::size_t n,
                                             std::mt19937_64& rng);

}  // namespace vantage::slam
