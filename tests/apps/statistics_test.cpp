// vantage eval's statistics against values known independently: closed forms, printed tables
// and textbook examples (as R reports them).

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/eval/statistics.hpp>

namespace {

using vantage::eval::mean_interval;
using vantage::eval::normal_cdf;
using vantage::eval::paired_t_test;
using vantage::eval::regularized_incomplete_beta;
using vantage::eval::student_t_cdf;
using vantage::eval::student_t_quantile;
using vantage::eval::wilcoxon_signed_rank;
using vantage::eval::WilcoxonMethod;

// Student's sleep data (Cushny and Peebles 1905): extra hours of sleep of ten patients under
// two drugs; R: t.test(extra ~ group, data = sleep, paired = TRUE).
const std::vector<double> kSleepDrug1 = {0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0};
const std::vector<double> kSleepDrug2 = {1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4};

// Hollander and Wolfe (1973, p. 29), Hamilton depression scale before (y) and after (x) a
// tranquilizer; R's ?wilcox.test example.
const std::vector<double> kDepressionX = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
const std::vector<double> kDepressionY = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};

// I_x(a, b) for whole a and b: the binomial tail P(X >= a), X ~ Bin(a + b - 1, x).
double binomial_tail(int a, int b, double x) {
  const int n = a + b - 1;
  double sum = 0.0;
  for (int j = a; j <= n; ++j) {
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0)) *
           std::pow(x, j) * std::pow(1.0 - x, n - j);
  }
  return sum;
}

TEST(IncompleteBetaTest, MatchesTheBinomialTailForWholeParameters) {
  EXPECT_NEAR(regularized_incomplete_beta(2, 3, 0.5), 0.6875, 1e-14);
  for (const auto& [a, b] : {std::pair{1, 1}, {2, 5}, {7, 3}, {12, 20}, {40, 40}}) {
    for (const double x : {0.01, 0.3, 0.5, 0.77, 0.99}) {
      EXPECT_NEAR(regularized_incomplete_beta(a, b, x), binomial_tail(a, b, x), 1e-12)
          << "a " << a << " b " << b << " x " << x;
    }
  }
}

TEST(IncompleteBetaTest, IsSymmetricAndBounded) {
  for (const double x : {0.0, 0.2, 0.6, 1.0}) {
    EXPECT_NEAR(regularized_incomplete_beta(2.5, 0.5, x),
                1.0 - regularized_incomplete_beta(0.5, 2.5, 1.0 - x), 1e-13);
  }
  EXPECT_EQ(regularized_incomplete_beta(3, 4, 0.0), 0.0);
  EXPECT_EQ(regularized_incomplete_beta(3, 4, 1.0), 1.0);
  EXPECT_TRUE(std::isnan(regularized_incomplete_beta(-1, 4, 0.5)));
  EXPECT_TRUE(std::isnan(regularized_incomplete_beta(1, 4, 1.5)));
}

TEST(StudentTTest, CdfMatchesTheClosedFormsOfOneAndTwoDegreesOfFreedom) {
  for (const double t : {-30.0, -2.0, -0.3, 0.0, 0.7, 4.0, 100.0}) {
    EXPECT_NEAR(student_t_cdf(t, 1), 0.5 + std::atan(t) / std::numbers::pi, 1e-13) << t;
    EXPECT_NEAR(student_t_cdf(t, 2), 0.5 + t / (2.0 * std::sqrt(2.0 + t * t)), 1e-13) << t;
  }
}

TEST(StudentTTest, QuantilesMatchPrintedTables) {
  // R: qt(p, df).
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706204736, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.302652730, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 5), 2.570581836, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228138852, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.042272456, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.995, 20), 2.845339710, 1e-8);
  EXPECT_NEAR(student_t_quantile(0.025, 10), -2.228138852, 1e-8);
  EXPECT_EQ(student_t_quantile(0.5, 7), 0.0);
  // Many degrees of freedom: the normal's 1.959964.
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), 1.959964, 1e-5);
  EXPECT_TRUE(std::isnan(student_t_quantile(1.0, 3)));
}

TEST(NormalTest, CdfMatchesKnownQuantiles) {
  EXPECT_DOUBLE_EQ(normal_cdf(0.0), 0.5);
  EXPECT_NEAR(normal_cdf(1.959963984540054), 0.975, 1e-15);
  EXPECT_NEAR(normal_cdf(-1.0), 0.158655253931457, 1e-15);
}

TEST(MeanIntervalTest, UsesStudentTWithTheSampleDeviation) {
  const std::vector<double> v = {2, 4, 4, 4, 5, 5, 7, 9};  // mean 5, sd sqrt(32 / 7)
  const auto m = mean_interval(v);
  EXPECT_EQ(m.n, 8u);
  EXPECT_DOUBLE_EQ(m.mean, 5.0);
  EXPECT_NEAR(m.sd, std::sqrt(32.0 / 7.0), 1e-12);
  const double half = 2.364624252 * m.sd / std::sqrt(8.0);  // qt(0.975, 7)
  EXPECT_NEAR(m.low, 5.0 - half, 1e-8);
  EXPECT_NEAR(m.high, 5.0 + half, 1e-8);
}

TEST(MeanIntervalTest, OneValueHasAMeanButNoInterval) {
  const auto m = mean_interval(std::vector<double>{3.0});
  EXPECT_EQ(m.mean, 3.0);
  EXPECT_TRUE(std::isnan(m.low) && std::isnan(m.high) && std::isnan(m.sd));
  EXPECT_TRUE(std::isnan(mean_interval(std::vector<double>{}).mean));
}

TEST(PairedTTestTest, MatchesTextbookExample) {
  // R: t = -4.0621, df = 9, p-value = 0.002833; 95 percent CI -2.4598858 -0.7001142; -1.58.
  const auto t = paired_t_test(kSleepDrug1, kSleepDrug2);
  EXPECT_EQ(t.n, 10u);
  EXPECT_DOUBLE_EQ(t.df, 9.0);
  EXPECT_NEAR(t.mean_difference, -1.58, 1e-12);
  EXPECT_NEAR(t.t, -4.062128, 1e-6);
  EXPECT_NEAR(t.p, 0.002832890, 1e-8);
  EXPECT_NEAR(t.low, -2.4598858, 1e-7);
  EXPECT_NEAR(t.high, -0.7001142, 1e-7);
}

TEST(PairedTTestTest, EqualDifferencesHaveNoStatistic) {
  const auto t = paired_t_test(std::vector<double>{3, 4, 5}, std::vector<double>{2, 3, 4});
  EXPECT_DOUBLE_EQ(t.mean_difference, 1.0);
  EXPECT_TRUE(std::isnan(t.t));
  EXPECT_TRUE(std::isnan(t.p));
}

TEST(WilcoxonTest, ExactMatchesTextbookExample) {
  // R: wilcox.test(x, y, paired = TRUE): V = 40, p-value = 0.03906 (one-sided 0.01953).
  const auto w = wilcoxon_signed_rank(kDepressionX, kDepressionY);
  EXPECT_TRUE(w.exact);
  EXPECT_EQ(w.n, 9u);
  EXPECT_DOUBLE_EQ(w.w_plus, 40.0);
  EXPECT_DOUBLE_EQ(w.w_minus, 5.0);
  EXPECT_NEAR(w.p, 20.0 / 512.0, 1e-15);
}

TEST(WilcoxonTest, NormalApproximationCorrectsForTiesAsR) {
  // R on the sleep data (one zero difference, one tie): V = 0, p-value = 0.009091 (normal
  // approximation with continuity correction, as R falls back to with ties).
  const auto w = wilcoxon_signed_rank(kSleepDrug1, kSleepDrug2, WilcoxonMethod::kNormal);
  EXPECT_FALSE(w.exact);
  EXPECT_EQ(w.n, 9u);  // the zero difference is dropped
  EXPECT_DOUBLE_EQ(w.w_plus, 0.0);
  // z = (0 - 22.5 + 0.5) / sqrt(9 * 10 * 19 / 24 - (2^3 - 2) / 48)
  EXPECT_NEAR(w.p, 2.0 * normal_cdf(-22.0 / std::sqrt(71.125)), 1e-15);
  EXPECT_NEAR(w.p, 0.009091, 5e-7);
}

TEST(WilcoxonTest, ExactWithTiesUsesTheObservedRanks) {
  // Every non-zero difference negative: only one of the 2^9 sign patterns is as extreme.
  const auto w = wilcoxon_signed_rank(kSleepDrug1, kSleepDrug2, WilcoxonMethod::kExact);
  EXPECT_TRUE(w.exact);
  EXPECT_NEAR(w.p, 2.0 / 512.0, 1e-15);
  // Three ties of rank 2: W+ takes 0, 2, 4 or 6 with weights 1, 3, 3, 1.
  const auto t = wilcoxon_signed_rank(std::vector<double>{1, 1, -1}, std::vector<double>{0, 0, 0},
                                      WilcoxonMethod::kExact);
  EXPECT_DOUBLE_EQ(t.w_plus, 4.0);
  EXPECT_NEAR(t.p, 1.0, 1e-15);  // 2 * min(7/8, 4/8) capped at 1
}

TEST(WilcoxonTest, ManyPairsUseTheNormalApproximation) {
  std::vector<double> a, b;
  for (int i = 1; i <= 60; ++i) {
    a.push_back(i);
    b.push_back(0);
  }
  const auto w = wilcoxon_signed_rank(a, b);
  EXPECT_FALSE(w.exact);
  EXPECT_DOUBLE_EQ(w.w_plus, 1830.0);
  const double z = (1830.0 - 915.0 - 0.5) / std::sqrt(60.0 * 61.0 * 121.0 / 24.0);
  EXPECT_NEAR(w.p, 2.0 * normal_cdf(-z), 1e-20);
}

TEST(WilcoxonTest, NoDifferenceGivesPOne) {
  const auto w = wilcoxon_signed_rank(std::vector<double>{2, 3}, std::vector<double>{2, 3});
  EXPECT_EQ(w.n, 0u);
  EXPECT_EQ(w.p, 1.0);
}

}  // namespace
