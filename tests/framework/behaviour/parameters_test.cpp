// Parameters: the store (declare, overrides, set), ROS 2 parameter files (wildcards, namespaces,
// nested keys) and every rejection with file, line and key; rejections when a container loads a
// component; and setting parameters at run time from another process (`vantage param`).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vantage/container.hpp>
#include <vantage/executor.hpp>
#include <vantage/parameter_file.hpp>
#include <vantage/parameters.hpp>

#include "child_process.hpp"
#include "test_support.hpp"

namespace vantage {
namespace {

using testing::ChildProcess;
using ::testing::HasSubstr;
using testing::run_vantage;
using testing::TempDir;
using testing::unique_name;

ParameterDescriptor int_range(std::int64_t from, std::int64_t to, std::uint64_t step = 0) {
  ParameterDescriptor d;
  d.integer_range = IntegerRange{from, to, step};
  return d;
}

ParameterDescriptor double_range(double from, double to, double step = 0.0) {
  ParameterDescriptor d;
  d.floating_point_range = FloatingPointRange{from, to, step};
  return d;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// --------------------------------------------------------------------------------------------
// ParameterStore

TEST(ParameterStoreTest, DeclareWithoutOverrideGivesTheDefault) {
  ParameterStore store;
  EXPECT_EQ(store.declare("count", 3, {}), ParameterValue(3));
  EXPECT_TRUE(store.has("count"));
  EXPECT_EQ(store.get("count"), ParameterValue(3));
  EXPECT_FALSE(store.get("missing").has_value());
  EXPECT_TRUE(store.errors().empty());
}

TEST(ParameterStoreTest, OverrideReplacesTheDefaultAndIsConsumed) {
  ParameterStore store(
      {{"count", ParameterValue(7), "f.yaml:3"}, {"other", ParameterValue(1), "f.yaml:4"}});
  EXPECT_EQ(store.declare("count", 3, int_range(0, 10)), ParameterValue(7));
  const auto unused = store.unused_overrides();
  ASSERT_EQ(unused.size(), 1u);
  EXPECT_EQ(unused.front().name, "other");
  EXPECT_EQ(unused.front().source, "f.yaml:4");
}

TEST(ParameterStoreTest, LastOverrideOfANameWins) {
  ParameterStore store(
      {{"gain", ParameterValue(0.1), "a.yaml:1"}, {"gain", ParameterValue(0.9), "b.yaml:1"}});
  EXPECT_EQ(store.declare("gain", 0.5, {}), ParameterValue(0.9));
  EXPECT_TRUE(store.unused_overrides().empty());
}

TEST(ParameterStoreTest, IntegerOverrideIsAcceptedForADouble) {
  ParameterStore store({{"gain", ParameterValue(2), "f.yaml:1"},
                        {"w", ParameterValue(std::vector<std::int64_t>{1, 2}), "f.yaml:2"}});
  const ParameterValue v = store.declare("gain", 0.5, {});
  ASSERT_EQ(v.type(), ParameterType::kDouble);
  EXPECT_DOUBLE_EQ(*v.get_if<double>(), 2.0);
  const ParameterValue w = store.declare("w", std::vector<double>{0.0}, {});
  EXPECT_EQ(w, ParameterValue(std::vector<double>{1.0, 2.0}));
}

TEST(ParameterStoreTest, OverrideOfTheWrongTypeIsRejectedWithItsSourceAndKey) {
  ParameterStore store({{"count", ParameterValue("many"), "conf.yaml:12"}});
  EXPECT_EQ(store.declare("count", 3, {}), ParameterValue(3));
  const auto errors = store.errors();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_THAT(errors.front(), HasSubstr("conf.yaml:12"));
  EXPECT_THAT(errors.front(), HasSubstr("'count'"));
  EXPECT_THAT(errors.front(), HasSubstr("integer"));
}

TEST(ParameterStoreTest, OverrideOutOfIntegerRangeIsRejectedWithItsSource) {
  ParameterStore store({{"count", ParameterValue(11), "conf.yaml:5"}});
  EXPECT_EQ(store.declare("count", 3, int_range(0, 10)), ParameterValue(3));
  ASSERT_EQ(store.errors().size(), 1u);
  EXPECT_THAT(store.errors().front(), HasSubstr("conf.yaml:5"));
  EXPECT_THAT(store.errors().front(), HasSubstr("'count' = 11 is out of range [0, 10]"));
}

TEST(ParameterStoreTest, OverrideOutOfDoubleRangeIsRejectedWithItsSource) {
  ParameterStore store({{"gain", ParameterValue(1.5), "conf.yaml:6"}});
  EXPECT_EQ(store.declare("gain", 0.5, double_range(0.0, 1.0)), ParameterValue(0.5));
  ASSERT_EQ(store.errors().size(), 1u);
  EXPECT_THAT(store.errors().front(), HasSubstr("conf.yaml:6"));
  EXPECT_THAT(store.errors().front(), HasSubstr("'gain' = 1.5 is out of range [0, 1]"));
}

TEST(ParameterStoreTest, RangeBoundsAreInclusive) {
  ParameterStore store({{"lo", ParameterValue(0), "f:1"}, {"hi", ParameterValue(1.0), "f:2"}});
  EXPECT_EQ(store.declare("lo", 5, int_range(0, 10)), ParameterValue(0));
  EXPECT_EQ(store.declare("hi", 0.5, double_range(0.0, 1.0)), ParameterValue(1.0));
  EXPECT_TRUE(store.errors().empty()) << joined(store.errors());
}

TEST(ParameterStoreTest, DeclaringTwiceIsAnError) {
  ParameterStore store;
  store.declare("x", 1, {});
  store.declare("x", 2, {});
  ASSERT_EQ(store.errors().size(), 1u);
  EXPECT_THAT(store.errors().front(), HasSubstr("'x' is declared twice"));
}

TEST(ParameterStoreTest, SetAcceptsAValidValueAndNotifiesObservers) {
  ParameterStore store;
  store.declare("count", 3, int_range(0, 10));
  std::vector<std::pair<std::string, ParameterValue>> seen;
  store.add_observer(
      [&](const std::string& n, const ParameterValue& v) { seen.emplace_back(n, v); });
  EXPECT_TRUE(store.set("count", 8).successful);
  EXPECT_EQ(store.get("count"), ParameterValue(8));
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen.front().first, "count");
  EXPECT_EQ(seen.front().second, ParameterValue(8));
}

TEST(ParameterStoreTest, SetRejectsUndeclaredWrongTypeOutOfRangeAndReadOnly) {
  ParameterStore store;
  store.declare("count", 3, int_range(0, 10));
  store.declare("gain", 0.5, double_range(0.0, 1.0));
  ParameterDescriptor ro;
  ro.read_only = true;
  store.declare("frame", "base_link", ro);
  int notifications = 0;
  store.add_observer([&](const std::string&, const ParameterValue&) { ++notifications; });

  const auto undeclared = store.set("nope", 1);
  EXPECT_FALSE(undeclared.successful);
  EXPECT_THAT(undeclared.reason, HasSubstr("'nope' is not declared"));

  const auto wrong_type = store.set("count", "seven");
  EXPECT_FALSE(wrong_type.successful);
  EXPECT_THAT(wrong_type.reason, HasSubstr("'count' is an integer, got a string"));

  const auto int_out = store.set("count", -1);
  EXPECT_FALSE(int_out.successful);
  EXPECT_THAT(int_out.reason, HasSubstr("out of range [0, 10]"));

  const auto double_out = store.set("gain", 1.01);
  EXPECT_FALSE(double_out.successful);
  EXPECT_THAT(double_out.reason, HasSubstr("out of range [0, 1]"));

  const auto read_only = store.set("frame", "map");
  EXPECT_FALSE(read_only.successful);
  EXPECT_THAT(read_only.reason, HasSubstr("'frame' is read only"));

  EXPECT_EQ(store.get("count"), ParameterValue(3));
  EXPECT_EQ(store.get("gain"), ParameterValue(0.5));
  EXPECT_EQ(store.get("frame"), ParameterValue("base_link"));
  EXPECT_EQ(notifications, 0);
}

TEST(ParameterStoreTest, SetHonoursRangeSteps) {
  ParameterStore store;
  store.declare("even", 0, int_range(0, 10, 2));
  store.declare("half", 0.0, double_range(0.0, 2.0, 0.5));
  EXPECT_TRUE(store.set("even", 4).successful);
  EXPECT_FALSE(store.set("even", 3).successful);
  EXPECT_TRUE(store.set("half", 1.5).successful);
  EXPECT_FALSE(store.set("half", 1.25).successful);
  EXPECT_EQ(store.get("even"), ParameterValue(4));
  EXPECT_EQ(store.get("half"), ParameterValue(1.5));
}

TEST(ParameterStoreTest, ValidatorsCanVetoAChange) {
  ParameterStore store;
  store.declare("label", "plain", {});
  store.add_validator([](const std::string&, const ParameterValue& v) {
    return v == ParameterValue("bad") ? SetParameterResult{false, "no bad labels"}
                                      : SetParameterResult{};
  });
  const auto r = store.set("label", "bad");
  EXPECT_FALSE(r.successful);
  EXPECT_EQ(r.reason, "no bad labels");
  EXPECT_TRUE(store.set("label", "good").successful);
  EXPECT_EQ(store.get("label"), ParameterValue("good"));
}

// --------------------------------------------------------------------------------------------
// ROS 2 parameter files

const ParameterOverride* find_override(const ParameterFileSection& s, const std::string& name) {
  for (const auto& p : s.parameters) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

TEST(ParameterFileTest, SectionsCarryNamespacesWildcardsNestedKeysAndLines) {
  TempDir dir;
  const auto path = dir.write("params.yaml",
                              "/robot:\n"                  // 1
                              "  slam:\n"                  // 2
                              "    ros__parameters:\n"     // 3
                              "      particles: 30\n"      // 4
                              "      laser:\n"             // 5
                              "        max_range: 30.5\n"  // 6
                              "        frames: [a, b]\n"   // 7
                              "/**:\n"                     // 8
                              "  ros__parameters:\n"       // 9
                              "    use_sim_time: true\n"   // 10
                              "talker:\n"                  // 11
                              "  ros__parameters:\n"       // 12
                              "    message: '42'\n"        // 13
                              "    ids: [1, 2, 3]\n"       // 14
                              "    mixed: [1, 2.5]\n");    // 15
  auto file = load_parameter_file(path);
  ASSERT_TRUE(file.has_value()) << file.error().message;
  ASSERT_EQ(file->sections.size(), 3u);
  const std::string p = path.string();

  const auto& slam = file->sections[0];
  EXPECT_EQ(slam.node_pattern, "/robot/slam");
  ASSERT_EQ(slam.parameters.size(), 3u);
  const auto* particles = find_override(slam, "particles");
  ASSERT_NE(particles, nullptr);
  EXPECT_EQ(particles->value, ParameterValue(30));
  EXPECT_EQ(particles->source, p + ":4");
  const auto* range = find_override(slam, "laser.max_range");
  ASSERT_NE(range, nullptr);
  EXPECT_EQ(range->value, ParameterValue(30.5));
  EXPECT_EQ(range->source, p + ":6");
  const auto* frames = find_override(slam, "laser.frames");
  ASSERT_NE(frames, nullptr);
  EXPECT_EQ(frames->value, ParameterValue(std::vector<std::string>{"a", "b"}));

  const auto& all = file->sections[1];
  EXPECT_EQ(all.node_pattern, "/**");
  ASSERT_EQ(all.parameters.size(), 1u);
  EXPECT_EQ(all.parameters[0].value, ParameterValue(true));
  EXPECT_EQ(all.parameters[0].source, p + ":10");

  const auto& talker = file->sections[2];
  EXPECT_EQ(talker.node_pattern, "/talker");
  EXPECT_EQ(find_override(talker, "message")->value, ParameterValue("42"));  // quoted: a string
  EXPECT_EQ(find_override(talker, "ids")->value,
            ParameterValue(std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(find_override(talker, "mixed")->value, ParameterValue(std::vector<double>{1.0, 2.5}));
}

TEST(ParameterFileTest, NodePatternsMatchLikeRos2) {
  EXPECT_TRUE(node_pattern_matches("/**", "/talker"));
  EXPECT_TRUE(node_pattern_matches("/**", "/robot/slam"));
  EXPECT_TRUE(node_pattern_matches("/robot/slam", "/robot/slam"));
  EXPECT_FALSE(node_pattern_matches("/robot/slam", "/slam"));
  EXPECT_FALSE(node_pattern_matches("/talker", "/robot/talker"));
  EXPECT_TRUE(node_pattern_matches("/robot/*", "/robot/slam"));
  EXPECT_FALSE(node_pattern_matches("/robot/*", "/robot/arm/slam"));
  EXPECT_FALSE(node_pattern_matches("/robot/*", "/robot"));
  EXPECT_TRUE(node_pattern_matches("/**/slam", "/slam"));
  EXPECT_TRUE(node_pattern_matches("/**/slam", "/a/b/slam"));
  EXPECT_FALSE(node_pattern_matches("/**/slam", "/a/b/slam2"));
  EXPECT_TRUE(node_pattern_matches("/robot/**", "/robot/arm/slam"));
}

TEST(ParameterFileTest, SpecificSectionsWinOverWildcardsWhateverTheirOrder) {
  TempDir dir;
  const auto path = dir.write("p.yaml",
                              "/robot/slam:\n"
                              "  ros__parameters: {particles: 30}\n"
                              "/**:\n"
                              "  ros__parameters: {particles: 10, beams: 60}\n");
  auto file = load_parameter_file(path);
  ASSERT_TRUE(file.has_value()) << file.error().message;
  ParameterStore slam(parameters_for_node({*file}, "/robot/slam"));
  EXPECT_EQ(slam.declare("particles", 1, {}), ParameterValue(30));
  EXPECT_EQ(slam.declare("beams", 1, {}), ParameterValue(60));
  ParameterStore other(parameters_for_node({*file}, "/mapper"));
  EXPECT_EQ(other.declare("particles", 1, {}), ParameterValue(10));
}

TEST(ParameterFileTest, LaterFilesWinOverEarlierOnes) {
  TempDir dir;
  auto a = load_parameter_file(dir.write("a.yaml", "/n:\n  ros__parameters: {x: 1}\n"));
  auto b = load_parameter_file(dir.write("b.yaml", "/n:\n  ros__parameters: {x: 2}\n"));
  ASSERT_TRUE(a && b);
  ParameterStore store(parameters_for_node({*a, *b}, "/n"));
  EXPECT_EQ(store.declare("x", 0, {}), ParameterValue(2));
}

TEST(ParameterFileTest, MissingFileIsReportedWithItsPath) {
  auto file = load_parameter_file("/nonexistent/dir/params.yaml");
  ASSERT_FALSE(file.has_value());
  EXPECT_EQ(file.error().code, ConfigError::kFileNotFound);
  EXPECT_THAT(file.error().message, HasSubstr("/nonexistent/dir/params.yaml"));
}

TEST(ParameterFileTest, MalformedYamlIsReportedWithFileAndLine) {
  TempDir dir;
  const auto path = dir.write("bad.yaml",
                              "talker:\n"
                              "  ros__parameters:\n"
                              "    ids: [1, 2\n"
                              "    other: 3\n");
  auto file = load_parameter_file(path);
  ASSERT_FALSE(file.has_value());
  EXPECT_EQ(file.error().code, ConfigError::kSyntax);
  EXPECT_THAT(file.error().message, ::testing::MatchesRegex(path.string() + ":[34]:.*"));
}

TEST(ParameterFileTest, ValueOutsideRosParametersIsRejectedWithLineAndKey) {
  TempDir dir;
  const auto path = dir.write("p.yaml", "talker:\n  ros__parameters: {a: 1}\nperiod_s: 3\n");
  auto file = load_parameter_file(path);
  ASSERT_FALSE(file.has_value());
  EXPECT_THAT(file.error().message, HasSubstr(path.string() + ":3"));
  EXPECT_THAT(file.error().message, HasSubstr("'period_s'"));
}

TEST(ParameterFileTest, RosParametersThatIsNotAMapIsRejectedWithLine) {
  TempDir dir;
  const auto path = dir.write("p.yaml", "talker:\n  ros__parameters: [1, 2]\n");
  auto file = load_parameter_file(path);
  ASSERT_FALSE(file.has_value());
  EXPECT_EQ(file.error().code, ConfigError::kWrongType);
  EXPECT_THAT(file.error().message, HasSubstr(path.string() + ":2"));
  EXPECT_THAT(file.error().message, HasSubstr("'/talker'"));
}

TEST(ParameterFileTest, ValueWithoutAValueIsRejectedWithLineAndKey) {
  TempDir dir;
  const auto path = dir.write("p.yaml", "talker:\n  ros__parameters:\n    ok: 1\n    empty:\n");
  auto file = load_parameter_file(path);
  ASSERT_FALSE(file.has_value());
  EXPECT_THAT(file.error().message, HasSubstr(path.string() + ":4"));
  EXPECT_THAT(file.error().message, HasSubstr("'empty'"));
}

TEST(ParameterFileTest, ListMixingTypesIsRejectedWithLineAndKey) {
  TempDir dir;
  const auto path =
      dir.write("p.yaml", "talker:\n  ros__parameters:\n    group:\n      bad: [1, x]\n");
  auto file = load_parameter_file(path);
  ASSERT_FALSE(file.has_value());
  EXPECT_EQ(file.error().code, ConfigError::kWrongType);
  EXPECT_THAT(file.error().message, HasSubstr(path.string() + ":4"));
  EXPECT_THAT(file.error().message, HasSubstr("'group.bad'"));
}

TEST(ParameterFileTest, ListOfMapsIsRejectedWithLineAndKey) {
  TempDir dir;
  const auto path =
      dir.write("p.yaml", "talker:\n  ros__parameters:\n    poses:\n      - {x: 1}\n");
  auto file = load_parameter_file(path);
  ASSERT_FALSE(file.has_value());
  EXPECT_THAT(file.error().message, HasSubstr(path.string() + ":4"));
  EXPECT_THAT(file.error().message, HasSubstr("'poses'"));
}

TEST(ParameterFileTest, CommandLineTextParsesLikeYaml) {
  EXPECT_EQ(*parse_parameter_text("30"), ParameterValue(30));
  EXPECT_EQ(*parse_parameter_text("-2"), ParameterValue(-2));
  EXPECT_EQ(*parse_parameter_text("2.5"), ParameterValue(2.5));
  EXPECT_EQ(*parse_parameter_text("1e3"), ParameterValue(1000.0));
  EXPECT_EQ(*parse_parameter_text("true"), ParameterValue(true));
  EXPECT_EQ(*parse_parameter_text("laser"), ParameterValue("laser"));
  EXPECT_EQ(*parse_parameter_text("'30'"), ParameterValue("30"));
  EXPECT_EQ(*parse_parameter_text("[1, 2]"), ParameterValue(std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(*parse_parameter_text("[1, 2.5]"), ParameterValue(std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(*parse_parameter_text("[a, b]"), ParameterValue(std::vector<std::string>{"a", "b"}));
  EXPECT_FALSE(parse_parameter_text("[1, 2").has_value());
}

// --------------------------------------------------------------------------------------------
// Parameters of components loaded by a container (test components from tests/plugins)

class ContainerParameterTest : public ::testing::Test {
 protected:
  ContainerParameterTest()
      : context_(testing::make_context(false)),
        executor_(context_),
        loader_({testing::test_plugin_dir()}),
        container_("params_container", context_, executor_, loader_) {}

  ParameterFile file(const std::string& text) {
    auto f = load_parameter_file(dir_.write("params" + std::to_string(files_++) + ".yaml", text));
    EXPECT_TRUE(f.has_value()) << f.error().message;
    return f ? *f : ParameterFile{};
  }
  std::string path(int index) const {
    return (dir_.path() / ("params" + std::to_string(index) + ".yaml")).string();
  }
  ComponentSpec spec(std::vector<ParameterFile> files, std::string name = "cfg") {
    ComponentSpec s;
    s.class_name = "vantage::behaviour::Configurable";
    s.name = std::move(name);
    s.parameter_files = std::move(files);
    s.source = "test spec";
    return s;
  }
  template <typename T>
  T value(const LoadedComponent& c, const std::string& name) {
    Node* node = container_.find(c.id);
    EXPECT_NE(node, nullptr);
    return node->get_parameter<T>(name);
  }

  TempDir dir_;
  int files_ = 0;
  std::shared_ptr<Context> context_;
  SingleThreadedExecutor executor_;
  ComponentLoader loader_;
  ComponentContainer container_;
};

TEST_F(ContainerParameterTest, ComponentTakesItsValuesFromMatchingSections) {
  auto f = file(
      "/**:\n"
      "  ros__parameters:\n"
      "    gain: 0.25\n"
      "    not_for_this_node: 1\n"
      "/cfg:\n"
      "  ros__parameters:\n"
      "    count: 7\n"
      "    laser: {max_range: 12.5}\n"
      "    weights: [3, 4]\n"
      "/other:\n"
      "  ros__parameters:\n"
      "    count: 1\n"
      "    only_other_has_this: 1\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->fully_qualified_name, "/cfg");
  EXPECT_EQ(value<std::int64_t>(*loaded, "count"), 7);
  EXPECT_DOUBLE_EQ(value<double>(*loaded, "gain"), 0.25);
  EXPECT_DOUBLE_EQ(value<double>(*loaded, "laser.max_range"), 12.5);
  EXPECT_EQ(value<std::vector<double>>(*loaded, "weights"), (std::vector<double>{3.0, 4.0}));
  EXPECT_EQ(value<std::string>(*loaded, "label"), "plain");
}

TEST_F(ContainerParameterTest, NamespacedSectionAppliesToTheNodeInThatNamespace) {
  auto f = file(
      "/robot:\n  cfg:\n    ros__parameters: {count: 9}\n"
      "/cfg:\n  ros__parameters: {count: 1}\n");
  ComponentSpec s = spec({f});
  s.node_namespace = "/robot";
  auto loaded = container_.load(s);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->fully_qualified_name, "/robot/cfg");
  EXPECT_EQ(value<std::int64_t>(*loaded, "count"), 9);
}

TEST_F(ContainerParameterTest, SectionNamedAfterTheComponentsDefaultNameApplies) {
  // The spec leaves the name to the component ("configurable"); its section must still apply.
  auto f = file("/configurable:\n  ros__parameters: {count: 8}\n");
  auto loaded = container_.load(spec({f}, ""));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(loaded->fully_qualified_name, "/configurable");
  EXPECT_EQ(value<std::int64_t>(*loaded, "count"), 8);
}

TEST_F(ContainerParameterTest, UnknownKeyForTheNodeIsRejectedWithFileLineAndKey) {
  auto f = file(
      "/cfg:\n"
      "  ros__parameters:\n"
      "    count: 4\n"
      "    cuont: 5\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_EQ(loaded.error().code, ComponentError::kConfiguration);
  EXPECT_THAT(loaded.error().message, HasSubstr(path(0) + ":4"));
  EXPECT_THAT(loaded.error().message, HasSubstr("unknown parameter 'cuont'"));
  EXPECT_THAT(loaded.error().message, HasSubstr("'/cfg'"));
  EXPECT_TRUE(container_.list().empty());
}

TEST_F(ContainerParameterTest, UnknownNestedKeyIsRejectedWithItsDottedName) {
  auto f = file("/cfg:\n  ros__parameters:\n    laser:\n      max_rnage: 5.0\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_THAT(loaded.error().message, HasSubstr(path(0) + ":4"));
  EXPECT_THAT(loaded.error().message, HasSubstr("'laser.max_rnage'"));
}

TEST_F(ContainerParameterTest, WrongTypeIsRejectedWithFileLineAndKey) {
  auto f = file("/cfg:\n  ros__parameters:\n    gain: 0.5\n    count: many\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_EQ(loaded.error().code, ComponentError::kConfiguration);
  EXPECT_THAT(loaded.error().message, HasSubstr(path(0) + ":4"));
  EXPECT_THAT(loaded.error().message, HasSubstr("'count' must be a integer"));
  EXPECT_THAT(loaded.error().message, HasSubstr("'many'"));
}

TEST_F(ContainerParameterTest, IntegerOutOfRangeIsRejectedWithFileLineAndKey) {
  auto f = file("/cfg:\n  ros__parameters:\n    count: 11\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_THAT(loaded.error().message, HasSubstr(path(0) + ":3"));
  EXPECT_THAT(loaded.error().message, HasSubstr("'count' = 11 is out of range [0, 10]"));
}

TEST_F(ContainerParameterTest, DoubleOutOfRangeIsRejectedWithFileLineAndKey) {
  auto f = file("/cfg:\n  ros__parameters:\n    laser:\n      max_range: 0.0\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_THAT(loaded.error().message, HasSubstr(path(0) + ":4"));
  EXPECT_THAT(loaded.error().message,
              HasSubstr("'laser.max_range' = 0 is out of range [0.1, 100]"));
}

TEST_F(ContainerParameterTest, WildcardValueOfTheWrongTypeIsRejectedForANodeThatDeclaresIt) {
  auto f = file("/**:\n  ros__parameters:\n    enabled: 3\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_THAT(loaded.error().message, HasSubstr(path(0) + ":3"));
  EXPECT_THAT(loaded.error().message, HasSubstr("'enabled' must be a bool"));
}

TEST_F(ContainerParameterTest, EveryProblemIsListedNotOnlyTheFirst) {
  auto f = file("/cfg:\n  ros__parameters:\n    count: 12\n    gain: 2.0\n    typo: 1\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_THAT(loaded.error().message, HasSubstr(path(0) + ":3"));
  EXPECT_THAT(loaded.error().message, HasSubstr(path(0) + ":4"));
  EXPECT_THAT(loaded.error().message, HasSubstr(path(0) + ":5"));
}

TEST_F(ContainerParameterTest, ComponentOwnValuesWinOverFiles) {
  auto f = file("/cfg:\n  ros__parameters: {count: 7}\n");
  ComponentSpec s = spec({f});
  s.parameters = {{"count", ParameterValue(2), "inline"}};
  auto loaded = container_.load(s);
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(value<std::int64_t>(*loaded, "count"), 2);
}

TEST_F(ContainerParameterTest, UnknownInlineValueIsRejectedWithItsSource) {
  ComponentSpec s = spec({});
  s.parameters = {{"colour", ParameterValue("red"), "demo.yaml:14"}};
  auto loaded = container_.load(s);
  ASSERT_FALSE(loaded.has_value());
  EXPECT_THAT(loaded.error().message, HasSubstr("demo.yaml:14"));
  EXPECT_THAT(loaded.error().message, HasSubstr("'colour'"));
}

TEST_F(ContainerParameterTest, ReadOnlyValueIsTakenAtStartButCannotBeSetLater) {
  auto f = file("/cfg:\n  ros__parameters: {frame: odom}\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_TRUE(loaded.has_value()) << loaded.error().message;
  EXPECT_EQ(value<std::string>(*loaded, "frame"), "odom");
  const auto r = container_.find(loaded->id)->parameters().set("frame", "map");
  EXPECT_FALSE(r.successful);
  EXPECT_THAT(r.reason, HasSubstr("read only"));
}

TEST_F(ContainerParameterTest, ConfigurationErrorReportedByTheComponentFailsTheLoad) {
  auto f = file("/cfg:\n  ros__parameters: {low: 5, high: 1}\n");
  auto loaded = container_.load(spec({f}));
  ASSERT_FALSE(loaded.has_value());
  EXPECT_EQ(loaded.error().code, ComponentError::kConfiguration);
  EXPECT_THAT(loaded.error().message, HasSubstr("low (5) must not exceed high (1)"));
}

// --------------------------------------------------------------------------------------------
// Run-time parameters over DDS, from other processes

class RemoteParameterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    node_ = unique_name("cfg");
    const auto composition =
        dir_.write("composition.yaml", "container: {name: " + unique_name("params") +
                                           "}\n"
                                           "components:\n"
                                           "  - class: vantage::behaviour::Configurable\n"
                                           "    name: " +
                                           node_ + "\n");
    container_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{testing::vantage_cli(), "run", composition.string()});
    ASSERT_TRUE(container_->wait_for_output("loaded vantage::behaviour::Configurable"))
        << container_->output();
  }

  testing::CommandResult param(std::vector<std::string> args) {
    args.insert(args.begin(), "param");
    return run_vantage(std::move(args));
  }

  TempDir dir_;
  std::string node_;
  std::unique_ptr<ChildProcess> container_;
};

TEST_F(RemoteParameterTest, SetFromAnotherProcessChangesTheValueTheNodeReports) {
  const std::string fqn = "/" + node_;
  auto before = param({"get", fqn, "count"});
  ASSERT_EQ(before.exit_code, 0) << before;
  EXPECT_THAT(before.out, HasSubstr("Integer value is: 3"));

  auto set = param({"set", fqn, "count", "7"});
  ASSERT_EQ(set.exit_code, 0) << set;
  EXPECT_THAT(set.out, HasSubstr("Set parameter successful"));
  auto after = param({"get", fqn, "count"});
  ASSERT_EQ(after.exit_code, 0) << after;
  EXPECT_THAT(after.out, HasSubstr("Integer value is: 7"));

  auto nested = param({"set", fqn, "laser.max_range", "12"});  // an integer for a double
  ASSERT_EQ(nested.exit_code, 0) << nested;
  auto nested_after = param({"get", fqn, "laser.max_range"});
  EXPECT_THAT(nested_after.out, HasSubstr("Double value is: 12.0"));

  auto list = param({"list", fqn});
  ASSERT_EQ(list.exit_code, 0) << list;
  for (const char* name : {"count", "gain", "laser.max_range", "frame", "use_sim_time"}) {
    EXPECT_THAT(list.out, HasSubstr(std::string("  ") + name + "\n"));
  }
  EXPECT_TRUE(container_->wait_for_output("parameter 'count' set to 7")) << container_->output();
  EXPECT_TRUE(container_->running());
}

TEST_F(RemoteParameterTest, RejectedSetsExitNonZeroWithTheReasonAndKeepTheValue) {
  const std::string fqn = "/" + node_;
  struct Case {
    std::string name, value, reason;
  };
  const std::vector<Case> cases = {
      {"count", "11", "out of range [0, 10]"},
      {"gain", "-0.5", "out of range [0, 1]"},
      {"count", "many", "'count' is an integer, got a string"},
      {"frame", "map", "'frame' is read only"},
      {"use_sim_time", "true", "'use_sim_time' is read only"},
      {"label", "forbidden", "label 'forbidden' is not allowed"},
      {"no_such_parameter", "1", "'no_such_parameter' is not declared"},
  };
  for (const auto& c : cases) {
    auto r = param({"set", fqn, c.name, c.value});
    EXPECT_TRUE(r.finished) << r;
    EXPECT_EQ(r.exit_code, 1) << r;
    EXPECT_THAT(r.err, HasSubstr("Setting parameter failed"));
    EXPECT_THAT(r.err, HasSubstr(c.reason)) << r;
  }
  auto count = param({"get", fqn, "count"});
  EXPECT_THAT(count.out, HasSubstr("Integer value is: 3"));
  auto frame = param({"get", fqn, "frame"});
  EXPECT_THAT(frame.out, HasSubstr("String value is: base_link"));
  EXPECT_TRUE(container_->running());
}

TEST_F(RemoteParameterTest, GetOfAnUndeclaredParameterExitsNonZero) {
  auto r = param({"get", "/" + node_, "no_such_parameter"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_THAT(r.out, HasSubstr("Parameter not set"));
}

}  // namespace
}  // namespace vantage
