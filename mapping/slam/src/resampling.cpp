#include <algorithm>
#include <cmath>
#include <limits>

#include <vantage/slam/resampling.hpp>

namespace vantage::slam {

std::vector<double> normalized_weights(std::span<const double> log_weights, double gain) {
  std::vector<double> w(log_weights.size(), 0.0);
  if (log_weights.empty()) return w;
  const double lmax = *std::max_element(log_weights.begin(), log_weights.end());
  double sum = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    w[i] = std::exp(gain * (log_weights[i] - lmax));
    sum += w[i];
  }
  for (double& v : w) v /= sum;
  return w;
}

double effective_sample_size(std::span<const double> weights) {
  double sq = 0.0;
  for (double w : weights) sq += w * w;
  return sq > 0.0 ? 1.0 / sq : 0.0;
}

std::vector<std::size_t> systematic_resample(std::span<const double> weights, std::size_t n,
                                             std::mt19937_64& rng) {
  std::vector<std::size_t> out;
  if (weights.empty() || n == 0) return out;
  out.reserve(n);
  double total = 0.0;
  for (double w : weights) total += w;
  const double step = total / static_cast<double>(n);
  std::uniform_real_distribution<double> uniform(0.0, step);
  double target = uniform(rng);
  double cumulative = weights[0];
  std::size_t i = 0;
  for (std::size_t k = 0; k < n; ++k) {
    while (target >= cumulative && i + 1 < weights.size()) cumulative += weights[++i];
    out.push_back(i);
    target += step;
  }
  return out;
}

}  // namespace vantage::slam
