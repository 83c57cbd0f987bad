#include <gtest/gtest.h>

#include <vantage/base/time.hpp>

namespace vantage {
namespace {

TEST(TimeTest, SplitsIntoSecondsAndNanoseconds) {
  const Time t = Time::from_sec_nanosec(1700000000, 123456789);
  EXPECT_EQ(t.sec(), 1700000000);
  EXPECT_EQ(t.nanosec(), 123456789u);
  EXPECT_EQ(t.to_string(), "1700000000.123456789");
}

TEST(TimeTest, NegativeTimesFloorTheSeconds) {
  const Time t(-1);  // one nanosecond before zero
  EXPECT_EQ(t.sec(), -1);
  EXPECT_EQ(t.nanosec(), 999999999u);
}

TEST(TimeTest, ArithmeticWithDurations) {
  const Time a = Time::from_seconds(1.5);
  const Time b = a + from_seconds(0.25);
  EXPECT_EQ((b - a).count(), 250'000'000);
  EXPECT_LT(a, b);
  EXPECT_DOUBLE_EQ(b.seconds(), 1.75);
}

}  // namespace
}  // namespace vantage
