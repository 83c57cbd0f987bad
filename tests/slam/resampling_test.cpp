#include <cmath>
#include <map>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/slam/resampling.hpp>

namespace vantage::slam {
namespace {

TEST(ResamplingTest, NormalizedWeightsFollowTheGainedLogWeights) {
  const std::vector<double> log_w = {0.0, -std::log(2.0), -std::log(4.0)};
  const std::vector<double> w = normalized_weights(log_w, 1.0);
  EXPECT_NEAR(w[0], 4.0 / 7.0, 1e-12);
  EXPECT_NEAR(w[1], 2.0 / 7.0, 1e-12);
  EXPECT_NEAR(w[2], 1.0 / 7.0, 1e-12);
  // A gain of 1/2 takes the square root of the ratios.
  const std::vector<double> soft = normalized_weights(log_w, 0.5);
  EXPECT_NEAR(soft[0] / soft[2], 2.0, 1e-12);
}

TEST(ResamplingTest, NormalizedWeightsSurviveHugeLogWeights) {
  const std::vector<double> w = normalized_weights(std::vector<double>{-1e6, -1e6 - 1.0}, 1.0);
  EXPECT_NEAR(w[0] + w[1], 1.0, 1e-12);
  EXPECT_NEAR(w[0] / w[1], std::exp(1.0), 1e-9);
}

TEST(ResamplingTest, EffectiveSampleSizeOfUniformAndDegenerateWeights) {
  EXPECT_NEAR(effective_sample_size(std::vector<double>(10, 0.1)), 10.0, 1e-9);
  EXPECT_NEAR(effective_sample_size(std::vector<double>{1.0, 0.0, 0.0}), 1.0, 1e-12);
  EXPECT_NEAR(effective_sample_size(std::vector<double>{0.5, 0.5, 0.0, 0.0}), 2.0, 1e-12);
}

TEST(ResamplingTest, SystematicDrawsEachParticleFloorOrCeilOfNTimesItsWeight) {
  const std::vector<double> w = {0.05, 0.30, 0.02, 0.13, 0.25, 0.25};
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<std::size_t> picks = systematic_resample(w, 20, rng);
    ASSERT_EQ(picks.size(), 20u);
    ASSERT_TRUE(std::is_sorted(picks.begin(), picks.end()));
    std::map<std::size_t, int> count;
    for (std::size_t i : picks) ++count[i];
    for (std::size_t i = 0; i < w.size(); ++i) {
      const double expected = 20.0 * w[i];
      EXPECT_GE(count[i], static_cast<int>(std::floor(expected - 1e-9))) << i;
      EXPECT_LE(count[i], static_cast<int>(std::ceil(expected + 1e-9))) << i;
    }
  }
}

TEST(ResamplingTest, SystematicKeepsTheOnlyLiveParticle) {
  std::mt19937_64 rng(1);
  const std::vector<std::size_t> picks =
      systematic_resample(std::vector<double>{0.0, 0.0, 1.0, 0.0}, 4, rng);
  EXPECT_EQ(picks, (std::vector<std::size_t>{2, 2, 2, 2}));
}

TEST(ResamplingTest, SystematicIsDeterministicForASeed) {
  const std::vector<double> w = {0.1, 0.2, 0.3, 0.4};
  std::mt19937_64 a(42), b(42);
  EXPECT_EQ(systematic_resample(w, 50, a), systematic_resample(w, 50, b));
}

TEST(ResamplingTest, SystematicIsUnbiasedOverManyDraws) {
  const std::vector<double> w = {0.125, 0.375, 0.0625, 0.4375};
  std::mt19937_64 rng(9);
  std::vector<double> total(w.size(), 0.0);
  const int trials = 4000;
  for (int t = 0; t < trials; ++t) {
    for (std::size_t i : systematic_resample(w, 3, rng)) total[i] += 1.0;
  }
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_NEAR(total[i] / (3.0 * trials), w[i], 0.01) << i;
  }
}

}  // namespace
}  // namespace vantage::slam
