#pragma once
// atan2 by a polynomial for atan on [0, 1] (Abramowitz & Stegun 4.4.47, error <= 2e-8) and
// octant folding: within about 3e-7 rad in float, at a fraction of std::atan2's cost.

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vantage::mapping {

inline float fast_atan2(float y, float x) {
  constexpr float kHalfPi = std::numbers::pi_v<float> / 2;
  constexpr float kPi = std::numbers::pi_v<float>;
  const float ax = std::abs(x), ay = std::abs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  const float a = lo / std::max(hi, 1e-30f);
  const float s = a * a;
  float r = -0.0040540580f;
  r = r * s + 0.0218612288f;
  r = r * s - 0.0559098861f;
  r = r * s + 0.0964200441f;
  r = r * s - 0.1390853351f;
  r = r * s + 0.1994653599f;
  r = r * s - 0.3332985605f;
  r = r * s + 0.9999993329f;
  r *= a;
  // Selects rather than branches, so that loops calling it vectorise.
  r = ay > ax ? kHalfPi - r : r;
  r = x < 0.0f ? kPi - r : r;
  return y < 0.0f ? -r : r;
}

}  // namespace vantage::mapping
