#include <vantage/base/time.hpp>

#include <fmt/format.h>

namespace vantage {

std::string Time::to_string() const {
  return fmt::format("{}{}.{:09d}", ns_ < 0 ? "-" : "", std::abs(ns_ / 1'000'000'000),
                     std::abs(ns_ % 1'000'000'000));
}

}  // namespace vantage
