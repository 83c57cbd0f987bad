#pragma once
// Hashing for noise: seeds and per-sample keys derived from one seed, so that every sensor sample
// (and every image column) gets its own noise whatever else was drawn before it.

#include <cstdint>

namespace vantage::sim::detail {

/// SplitMix64 finaliser: a well-mixed 64-bit hash of x.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace vantage::sim::detail
