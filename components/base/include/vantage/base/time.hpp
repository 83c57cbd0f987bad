#pragma once
// Time points and durations with nanosecond resolution. A Time is measured on some clock:
// system time (nanoseconds since the Unix epoch) or simulated time (nanoseconds since the start
// of the simulation); see vantage::Clock in the framework for where a Time comes from.

#include <chrono>
#include <cstdint>
#include <string>

namespace vantage {

using Duration = std::chrono::nanoseconds;

class Time {
 public:
  constexpr Time() = default;
  constexpr explicit Time(std::int64_t nanoseconds) : ns_(nanoseconds) {}

  static constexpr Time from_seconds(double seconds) {
    return Time(static_cast<std::int64_t>(seconds * 1e9 + (seconds >= 0 ? 0.5 : -0.5)));
  }
  static constexpr Time from_sec_nanosec(std::int32_t sec, std::uint32_t nanosec) {
    return Time(static_cast<std::int64_t>(sec) * 1'000'000'000 + nanosec);
  }

  constexpr std::int64_t nanoseconds() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) * 1e-9; }
  /// Whole seconds and the nanosecond remainder, as builtin_interfaces/Time carries them.
  constexpr std::int32_t sec() const { return static_cast<std::int32_t>(floor_div()); }
  constexpr std::uint32_t nanosec() const {
    return static_cast<std::uint32_t>(ns_ - floor_div() * 1'000'000'000);
  }
  constexpr bool is_zero() const { return ns_ == 0; }

  constexpr Time operator+(Duration d) const { return Time(ns_ + d.count()); }
  constexpr Time operator-(Duration d) const { return Time(ns_ - d.count()); }
  constexpr Duration operator-(Time other) const { return Duration(ns_ - other.ns_); }
  constexpr Time& operator+=(Duration d) {
    ns_ += d.count();
    return *this;
  }
  constexpr auto operator<=>(const Time&) const = default;

  /// "12.345678901" (seconds with nanoseconds).
  std::string to_string() const;

 private:
  constexpr std::int64_t floor_div() const {
    return ns_ >= 0 ? ns_ / 1'000'000'000 : -((-ns_ + 999'999'999) / 1'000'000'000);
  }
  std::int64_t ns_ = 0;
};

constexpr double to_seconds(Duration d) { return static_cast<double>(d.count()) * 1e-9; }
constexpr Duration from_seconds(double seconds) {
  return Duration(static_cast<std::int64_t>(seconds * 1e9 + (seconds >= 0 ? 0.5 : -0.5)));
}

}  // namespace vantage
