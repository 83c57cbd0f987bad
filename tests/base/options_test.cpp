#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include <vantage/base/options.hpp>
#include <vantage/base/result.hpp>

namespace vantage::options {
namespace {

enum class Mode { kFast, kCareful };

struct Inner {
  double radius = 0.5;
  int count = 3;
};

struct Sample {
  int beams = 180;
  double range = 5.0;
  bool enabled = true;
  std::string frame = "map";
  Mode mode = Mode::kFast;
  std::chrono::nanoseconds timeout = std::chrono::milliseconds(500);
  std::vector<double> mount{0.0, 0.0, 0.0, 0.0};
  Inner inner;
  double lower = 0.1;
  double upper = 0.9;

  Result<void, int> validate() const {
    if (!(lower < upper)) return fail(1, "lower {} must be below upper {}", lower, upper);
    return {};
  }
};

Schema<Inner> inner_schema() {
  Schema<Inner> s;
  s.add("radius", &Inner::radius, {.min = 0.0, .max = 2.0, .min_exclusive = true}, "m", "Radius")
      .add("count", &Inner::count, {1, 10}, "", "Count");
  return s;
}

Schema<Sample> sample_schema() {
  Schema<Sample> s;
  s.add("beams", &Sample::beams, {1, 1000}, "", "Beams")
      .add("range", &Sample::range, {0.1, 30.0}, "m", "Range")
      .add("enabled", &Sample::enabled, "On or off")
      .add("frame", &Sample::frame, "Frame")
      .add("mode", &Sample::mode, {{"fast", Mode::kFast}, {"careful", Mode::kCareful}}, "Mode")
      .add("timeout", &Sample::timeout, {0.0, 60.0}, "Time-out")
      .add("mount", &Sample::mount, "m", "Mount", 4)
      .nest("inner", &Sample::inner, inner_schema())
      .add("lower", &Sample::lower, {0.0, 1.0}, "", "Lower")
      .add("upper", &Sample::upper, {0.0, 1.0}, "", "Upper");
  return s;
}

TEST(OptionsSchemaTest, DescribesEachOptionWithItsDefaultRangeAndUnit) {
  const Schema<Sample> s = sample_schema();
  const Sample defaults;
  const Field* range = s.find("range");
  ASSERT_NE(range, nullptr);
  EXPECT_EQ(range->kind, Kind::kDouble);
  EXPECT_EQ(range->unit, "m");
  EXPECT_EQ(range->full_description(), "Range [m]");
  ASSERT_TRUE(range->real_range.has_value());
  EXPECT_DOUBLE_EQ(range->real_range->max, 30.0);
  EXPECT_EQ(std::get<double>(range->get(&defaults)), 5.0);
  EXPECT_EQ(std::get<std::int64_t>(s.find("beams")->get(&defaults)), 180);
  EXPECT_EQ(std::get<std::string>(s.find("mode")->get(&defaults)), "fast");
  EXPECT_EQ(std::get<double>(s.find("timeout")->get(&defaults)), 0.5);
  EXPECT_EQ(s.find("timeout")->unit, "s");
  EXPECT_EQ(std::get<std::int64_t>(s.find("inner.count")->get(&defaults)), 3);
  EXPECT_EQ(s.find("mode")->choices, (std::vector<std::string>{"fast", "careful"}));
}

TEST(OptionsSchemaTest, SetRefusesValuesOutsideTheRangeTheTypeOrTheChoices) {
  const Schema<Sample> s = sample_schema();
  Sample o;
  EXPECT_FALSE(s.find("beams")->set(&o, std::int64_t{1000}).has_value());
  EXPECT_EQ(o.beams, 1000);
  const auto too_many = s.find("beams")->set(&o, std::int64_t{1001});
  ASSERT_TRUE(too_many.has_value());
  EXPECT_NE(too_many->find("beams"), std::string::npos) << *too_many;
  EXPECT_NE(too_many->find("[1, 1000]"), std::string::npos) << *too_many;
  EXPECT_EQ(o.beams, 1000);
  EXPECT_TRUE(s.find("beams")->set(&o, 2.5).has_value());
  EXPECT_TRUE(s.find("range")->set(&o, std::nan("")).has_value());
  EXPECT_FALSE(s.find("range")->set(&o, std::int64_t{2}).has_value()) << "an integer for a real";
  EXPECT_EQ(o.range, 2.0);
  const auto closed = s.find("inner.radius")->set(&o, 0.0);
  ASSERT_TRUE(closed.has_value()) << "open lower end";
  EXPECT_TRUE(closed->starts_with("inner.radius: ")) << *closed;
  EXPECT_FALSE(s.find("inner.radius")->set(&o, 2.0).has_value());
  EXPECT_EQ(o.inner.radius, 2.0);
  EXPECT_TRUE(s.find("mode")->set(&o, std::string("reckless")).has_value());
  EXPECT_FALSE(s.find("mode")->set(&o, std::string("careful")).has_value());
  EXPECT_EQ(o.mode, Mode::kCareful);
  EXPECT_TRUE(s.find("mount")->set(&o, std::vector<double>{1.0, 2.0}).has_value());
  EXPECT_FALSE(s.find("mount")->set(&o, std::vector<std::int64_t>{1, 2, 3, 4}).has_value());
  EXPECT_EQ(o.mount, (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
  EXPECT_FALSE(s.find("timeout")->set(&o, 2.0).has_value());
  EXPECT_EQ(o.timeout, std::chrono::seconds(2));
}

TEST(OptionsSchemaTest, ChecksFieldsAndThenTheWholeSetWithValidate) {
  const Schema<Sample> s = sample_schema();
  Sample o;
  EXPECT_FALSE(s.check_fields(o).has_value());
  EXPECT_FALSE(s.check(o).has_value());
  o.lower = 0.95;
  EXPECT_FALSE(s.check_fields(o).has_value());
  const auto crossed = s.check(o);
  ASSERT_TRUE(crossed.has_value());
  EXPECT_NE(crossed->find("below upper"), std::string::npos);
  o = Sample{};
  o.beams = 0;
  ASSERT_TRUE(s.check_fields(o).has_value());
  EXPECT_NE(s.check_fields(o)->find("beams"), std::string::npos);
}

TEST(OptionsSchemaTest, AnOptionAddedTwiceIsAProgrammingError) {
  Schema<Sample> s;
  s.add("beams", &Sample::beams, {1, 10}, "", "Beams");
  EXPECT_THROW(s.add("beams", &Sample::beams, {1, 10}, "", "Beams again"), std::logic_error);
  EXPECT_THROW(Schema<Sample>{}.read_only(), std::logic_error);
}

TEST(OptionsSchemaTest, WithoutLeavesOutAnOptionAndReadOnlyMarksTheLastOne) {
  Schema<Sample> s = sample_schema();
  s.without("inner.count");
  EXPECT_EQ(s.find("inner.count"), nullptr);
  EXPECT_NE(s.find("inner.radius"), nullptr);
  s.add("again", &Sample::upper, {0.0, 1.0}, "", "Upper").read_only();
  EXPECT_TRUE(s.find("again")->read_only);
  EXPECT_FALSE(s.find("upper")->read_only);
}

TEST(OptionSetTest, HoldsOptionsOfAnyTypeAndClonesDoNotShareValues) {
  OptionSet a = OptionSet::of(sample_schema());
  OptionSet b = a.clone();
  const Field* beams = a.find("beams");
  ASSERT_NE(beams, nullptr);
  EXPECT_FALSE(a.set(*beams, std::int64_t{7}).has_value());
  EXPECT_EQ(a.as<Sample>().beams, 7);
  EXPECT_EQ(b.as<Sample>().beams, 180);
  OptionSet c = a;  // a copy shares until one of them changes
  EXPECT_FALSE(c.set(*c.find("beams"), std::int64_t{9}).has_value());
  EXPECT_EQ(a.as<Sample>().beams, 7);
  EXPECT_EQ(c.as<Sample>().beams, 9);
  EXPECT_THROW((void)a.as<Inner>(), std::logic_error);
  EXPECT_FALSE(a.check().has_value());
}

}  // namespace
}  // namespace vantage::options
