// vantage::bind: options described by a schema become node parameters, once.
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/base/options.hpp>
#include <vantage/base/result.hpp>
#include <vantage/node.hpp>
#include <vantage/option_binding.hpp>

namespace vantage {
namespace {

struct BeamOptions {
  int beams = 180;
  double max_range = 5.0;
  double min_range = 0.45;
  std::string frame = "laser";

  Result<void, int> validate() const {
    if (!(min_range < max_range)) {
      return fail(1, "min_range {} must be below max_range {}", min_range, max_range);
    }
    return {};
  }
  static const options::Schema<BeamOptions>& schema() {
    static const options::Schema<BeamOptions> s = [] {
      options::Schema<BeamOptions> o;
      o.add("beams", &BeamOptions::beams, {1, 100000}, "", "Beams of a panorama")
          .add("max_range", &BeamOptions::max_range, {0.05, 100.0}, "m", "Range of a beam")
          .add("min_range", &BeamOptions::min_range, {0.0, 100.0}, "m", "Nearer is no return")
          .add("frame", &BeamOptions::frame, "Frame of the beams")
          .read_only();
      return o;
    }();
    return s;
  }
};

std::shared_ptr<Context> in_process() {
  ContextOptions o;
  o.enable_dds = false;
  return Context::create(o);
}

NodeOptions with(std::vector<ParameterOverride> overrides) {
  NodeOptions o;
  o.context = in_process();
  o.start_parameter_services = false;
  o.parameter_overrides = std::move(overrides);
  return o;
}

TEST(OptionBindingTest, DeclaresEveryOptionUnderThePrefixWithItsDescriptor) {
  Node node("planner", with({}));
  auto bound = bind(node, "csqmi", BeamOptions::schema());
  ASSERT_TRUE(bound.has_value());
  EXPECT_EQ(bound->get().beams, 180);
  const auto names = node.parameters().names();
  for (const char* n : {"csqmi.beams", "csqmi.max_range", "csqmi.min_range", "csqmi.frame"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  const auto d = node.parameters().describe("csqmi.max_range");
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->description, "Range of a beam [m]");
  ASSERT_TRUE(d->floating_point_range.has_value());
  EXPECT_DOUBLE_EQ(d->floating_point_range->from, 0.05);
  EXPECT_DOUBLE_EQ(d->floating_point_range->to, 100.0);
  EXPECT_EQ(node.get_parameter<std::int64_t>("csqmi.beams"), 180);
  EXPECT_TRUE(node.configuration_errors().empty());
}

TEST(OptionBindingTest, OverridesAreReadAndBadOnesAreReportedWithTheirSource) {
  Node good("planner", with({{"csqmi.beams", ParameterValue(90), "robot.yaml:4"},
                             {"csqmi.max_range", ParameterValue(3), "robot.yaml:5"}}));
  auto bound = bind(good, "csqmi", BeamOptions::schema());
  ASSERT_TRUE(bound.has_value());
  EXPECT_EQ(bound->get().beams, 90);
  EXPECT_DOUBLE_EQ(bound->get().max_range, 3.0);

  Node bad("planner", with({{"csqmi.beams", ParameterValue(0), "robot.yaml:7"}}));
  EXPECT_FALSE(bind(bad, "csqmi", BeamOptions::schema()).has_value());
  const auto errors = bad.configuration_errors();
  ASSERT_FALSE(errors.empty());
  EXPECT_NE(errors.front().find("robot.yaml:7"), std::string::npos) << errors.front();
  EXPECT_NE(errors.front().find("csqmi.beams"), std::string::npos) << errors.front();
}

TEST(OptionBindingTest, TheWholeSetIsCheckedAfterEveryOptionIsRead) {
  Node node("planner", with({{"csqmi.min_range", ParameterValue(6.0), "robot.yaml:2"}}));
  EXPECT_FALSE(bind(node, "csqmi", BeamOptions::schema()).has_value());
  const auto errors = node.configuration_errors();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors.front().find("must be below max_range"), std::string::npos) << errors.front();
  EXPECT_NE(errors.front().find("csqmi.*"), std::string::npos) << errors.front();
}

TEST(OptionBindingTest, WithoutOnChangeTheParametersAreReadOnly) {
  Node node("planner", with({}));
  auto bound = bind(node, "", BeamOptions::schema());
  ASSERT_TRUE(bound.has_value());
  const SetParameterResult r = node.parameters().set("beams", ParameterValue(10));
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(bound->get().beams, 180);
}

TEST(OptionBindingTest, WithOnChangeAChangeIsCheckedThenApplied) {
  Node node("planner", with({}));
  std::vector<int> seen;
  auto bound = bind(node, "csqmi", BeamOptions::schema(), BeamOptions{},
                    [&](const BeamOptions& o) { seen.push_back(o.beams); });
  ASSERT_TRUE(bound.has_value());
  EXPECT_TRUE(node.parameters().set("csqmi.beams", ParameterValue(360)).successful);
  EXPECT_EQ(bound->get().beams, 360);
  EXPECT_EQ(seen, std::vector<int>{360});
  // Out of range: refused by the range; inconsistent: refused by validate(); read-only option.
  EXPECT_FALSE(node.parameters().set("csqmi.beams", ParameterValue(0)).successful);
  const SetParameterResult crossed = node.parameters().set("csqmi.min_range", ParameterValue(9.0));
  EXPECT_FALSE(crossed.successful);
  EXPECT_NE(crossed.reason.find("must be below max_range"), std::string::npos) << crossed.reason;
  EXPECT_FALSE(node.parameters().set("csqmi.frame", ParameterValue("base")).successful);
  EXPECT_EQ(bound->get().beams, 360);
  EXPECT_DOUBLE_EQ(bound->get().min_range, 0.45);
  EXPECT_EQ(seen.size(), 1u);
  EXPECT_EQ(node.get_parameter<std::int64_t>("csqmi.beams"), 360);
}

TEST(OptionBindingTest, DefaultsGivenByTheCallerReplaceTheStructsInitialisers) {
  Node node("planner", with({}));
  BeamOptions defaults;
  defaults.beams = 72;
  auto bound = bind(node, "p", BeamOptions::schema(), defaults);
  ASSERT_TRUE(bound.has_value());
  EXPECT_EQ(node.get_parameter<std::int64_t>("p.beams"), 72);
}

TEST(ParameterStoreTest, TakeOverridesMarksThemUsed) {
  ParameterStore store({{"frontier.free_threshold", ParameterValue(20), "a.yaml:1"},
                        {"csqmi.beams", ParameterValue(20), "a.yaml:2"}});
  const auto taken = store.take_overrides("frontier.");
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken.front().name, "frontier.free_threshold");
  const auto unused = store.unused_overrides();
  ASSERT_EQ(unused.size(), 1u);
  EXPECT_EQ(unused.front().name, "csqmi.beams");
  EXPECT_EQ(store.override_source("csqmi.beams"), "a.yaml:2");
}

}  // namespace
}  // namespace vantage
