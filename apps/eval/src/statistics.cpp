#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <vantage/eval/statistics.hpp>

namespace vantage::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The continued fraction of I_x(a, b) (Numerical Recipes' betacf, modified Lentz); converges
// quickly for x < (a + 1) / (a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  constexpr int kMaxIterations = 1000;
  constexpr double kEpsilon = 1e-16;
  constexpr double kTiny = 1e-300;
  auto guard = [](double v) { return std::abs(v) < kTiny ? kTiny : v; };
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 / guard(1.0 - qab * x / qap);
  double h = d;
  for (int m = 1; m <= kMaxIterations; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 / guard(1.0 + aa * d);
    c = guard(1.0 + aa / c);
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 / guard(1.0 + aa * d);
    c = guard(1.0 + aa / c);
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1.0) < kEpsilon) break;
  }
  return h;
}

double mean_of(std::span<const double> v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double sd_of(std::span<const double> v, double mean) {
  double ss = 0.0;
  for (const double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

}  // namespace

double regularized_incomplete_beta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0) || !(x <= 1.0)) return kNaN;
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_continued_fraction(a, b, x) / a;
  return 1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b;
}

double student_t_cdf(double t, double df) {
  if (!(df > 0.0) || std::isnan(t)) return kNaN;
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  // P(|T| > |t|) = I_{df / (df + t^2)}(df / 2, 1 / 2).
  const double tail = 0.5 * regularized_incomplete_beta(0.5 * df, 0.5, df / (df + t * t));
  return t > 0.0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double df) {
  if (!(p > 0.0) || !(p < 1.0) || !(df > 0.0)) return kNaN;
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -student_t_quantile(1.0 - p, df);
  // The cdf rises with t: bracket the root, then halve the bracket to the last bit.
  double low = 0.0, high = 1.0;
  while (student_t_cdf(high, df) < p) {
    low = high;
    high *= 2.0;
    if (high > 1e300) return std::numeric_limits<double>::infinity();
  }
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (low + high);
    if (mid <= low || mid >= high) break;
    (student_t_cdf(mid, df) < p ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

double normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

MeanInterval mean_interval(std::span<const double> values, double confidence) {
  MeanInterval m;
  m.n = values.size();
  if (m.n == 0) {
    m.mean = m.sd = m.low = m.high = kNaN;
    return m;
  }
  m.mean = mean_of(values);
  if (m.n < 2) {
    m.sd = m.low = m.high = kNaN;
    return m;
  }
  m.sd = sd_of(values, m.mean);
  const double half = student_t_quantile(0.5 + 0.5 * confidence, static_cast<double>(m.n - 1)) *
                      m.sd / std::sqrt(static_cast<double>(m.n));
  m.low = m.mean - half;
  m.high = m.mean + half;
  return m;
}

PairedTTest paired_t_test(std::span<const double> a, std::span<const double> b, double confidence) {
  const std::size_t n = std::min(a.size(), b.size());
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = a[i] - b[i];
  const MeanInterval m = mean_interval(d, confidence);
  PairedTTest t;
  t.n = n;
  t.mean_difference = m.mean;
  t.low = m.low;
  t.high = m.high;
  t.df = n >= 1 ? static_cast<double>(n - 1) : kNaN;
  if (n < 2 || !(m.sd > 0.0)) {
    t.t = t.p = kNaN;
    return t;
  }
  t.t = m.mean / (m.sd / std::sqrt(static_cast<double>(n)));
  t.p = regularized_incomplete_beta(0.5 * t.df, 0.5, t.df / (t.df + t.t * t.t));
  return t;
}

WilcoxonTest wilcoxon_signed_rank(std::span<const double> a, std::span<const double> b,
                                  WilcoxonMethod method) {
  std::vector<double> d;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (a[i] != b[i]) d.push_back(a[i] - b[i]);
  }
  WilcoxonTest w;
  w.n = d.size();
  if (w.n == 0) return w;
  std::sort(d.begin(), d.end(), [](double x, double y) { return std::abs(x) < std::abs(y); });
  // Mid-ranks, doubled so that they are integers: a run of tied |d| from position i to j - 1
  // (0-based) takes rank (i + 1 + j) / 2.
  std::vector<int> rank2(w.n);
  double tie_term = 0.0;  // sum of t^3 - t over the runs of ties
  for (std::size_t i = 0; i < w.n;) {
    std::size_t j = i + 1;
    while (j < w.n && std::abs(d[j]) == std::abs(d[i])) ++j;
    for (std::size_t k = i; k < j; ++k) rank2[k] = static_cast<int>(i + 1 + j);
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    i = j;
  }
  int observed2 = 0;  // doubled W+
  for (std::size_t i = 0; i < w.n; ++i) {
    if (d[i] > 0) observed2 += rank2[i];
  }
  const double n = static_cast<double>(w.n);
  w.w_plus = observed2 / 2.0;
  w.w_minus = n * (n + 1.0) / 2.0 - w.w_plus;
  w.exact = method == WilcoxonMethod::kExact ||
            (method == WilcoxonMethod::kAuto && w.n < kWilcoxonExactBelow);
  if (w.exact) {
    // Number of sign assignments giving each doubled W+ (counts up to 2^n stay exact in a
    // double below n = 53).
    const int total2 = std::accumulate(rank2.begin(), rank2.end(), 0);
    std::vector<double> ways(static_cast<std::size_t>(total2) + 1, 0.0);
    ways[0] = 1.0;
    int reach = 0;
    for (const int r : rank2) {
      for (int s = reach; s >= 0; --s) ways[static_cast<std::size_t>(s + r)] += ways[s];
      reach += r;
    }
    double below = 0.0, above = 0.0, all = 0.0;
    for (int s = 0; s <= total2; ++s) {
      all += ways[s];
      if (s <= observed2) below += ways[s];
      if (s >= observed2) above += ways[s];
    }
    w.p = std::min(1.0, 2.0 * std::min(below, above) / all);
    return w;
  }
  const double mean = n * (n + 1.0) / 4.0;
  const double variance = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - tie_term / 48.0;
  if (!(variance > 0.0)) return w;
  const double offset = w.w_plus - mean;
  const double corrected = offset > 0 ? offset - 0.5 : offset < 0 ? offset + 0.5 : 0.0;
  const double z = corrected / std::sqrt(variance);
  w.p = std::min(1.0, 2.0 * normal_cdf(-std::abs(z)));
  return w;
}

}  // namespace vantage::eval
