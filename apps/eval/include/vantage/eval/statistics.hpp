#pragma once
// Statistics for comparing exploration missions: the Student t and normal distributions, means
// with confidence intervals, and paired tests (Student's paired t-test, the Wilcoxon
// signed-rank test). Pure functions, no I/O.
//
// Undefined figures (a confidence interval of one value, a t statistic of differences that are
// all equal) are NaN; callers print them as such.

#include <cstddef>
#include <span>

namespace vantage::eval {

/// The regularized incomplete beta function I_x(a, b) for a, b > 0 and x in [0, 1]
/// (continued fraction, modified Lentz). NaN outside the domain.
double regularized_incomplete_beta(double a, double b, double x);

/// P(T <= t) for Student's t with `df` > 0 degrees of freedom.
double student_t_cdf(double t, double df);
/// The t with P(T <= t) = p, p in (0, 1).
double student_t_quantile(double p, double df);
/// P(Z <= z) for the standard normal.
double normal_cdf(double z);

/// Mean of `values` with its two-sided confidence interval from Student's t.
struct MeanInterval {
  std::size_t n = 0;
  double mean = 0.0;  ///< NaN when n = 0
  double sd = 0.0;    ///< sample standard deviation (n - 1); NaN when n < 2
  double low = 0.0;   ///< NaN when n < 2
  double high = 0.0;  ///< NaN when n < 2
};
MeanInterval mean_interval(std::span<const double> values, double confidence = 0.95);

/// Student's paired t-test of a - b (two-sided), with the interval of the mean difference.
struct PairedTTest {
  std::size_t n = 0;
  double mean_difference = 0.0;
  double low = 0.0;  ///< confidence interval of the mean difference
  double high = 0.0;
  double t = 0.0;  ///< NaN when n < 2 or the differences are all equal
  double df = 0.0;
  double p = 0.0;  ///< two-sided; NaN when t is
};
/// `a` and `b` are paired by index and have the same size.
PairedTTest paired_t_test(std::span<const double> a, std::span<const double> b,
                          double confidence = 0.95);

enum class WilcoxonMethod {
  kAuto,    ///< exact below kWilcoxonExactBelow non-zero differences, else normal
  kExact,   ///< the exact permutation distribution of the (mid-)ranks
  kNormal,  ///< normal approximation, tie variance correction and continuity correction
};
/// As R's wilcox.test: exact below 50 non-zero differences.
inline constexpr std::size_t kWilcoxonExactBelow = 50;

/// The Wilcoxon signed-rank test of a - b (two-sided). Zero differences are dropped before
/// ranking (Wilcoxon's rule); tied absolute differences take their mean rank. The exact
/// distribution is that of the sum of the positive ranks when each sign is + or - with
/// probability 1/2, with the observed ranks (so it stays exact with ties).
struct WilcoxonTest {
  std::size_t n = 0;    ///< non-zero differences
  double w_plus = 0.0;  ///< sum of the ranks of the positive differences
  double w_minus = 0.0;
  double p = 1.0;      ///< two-sided; 1 when n = 0
  bool exact = false;  ///< which method gave p
};
WilcoxonTest wilcoxon_signed_rank(std::span<const double> a, std::span<const double> b,
                                  WilcoxonMethod method = WilcoxonMethod::kAuto);

}  // namespace vantage::eval
