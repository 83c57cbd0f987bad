#include <gtest/gtest.h>

#include <vantage/base/yaml_reader.hpp>

namespace vantage {
namespace {

YamlMap parse_map(const std::string& text) {
  auto doc = parse_yaml(text, "test.yaml");
  EXPECT_TRUE(doc.has_value());
  auto map = YamlMap::from(*doc, "test.yaml");
  EXPECT_TRUE(map.has_value());
  return *map;
}

TEST(YamlMapTest, ReadsTypedValuesAndDefaults) {
  YamlMap m = parse_map("a: 3\nb: 2.5\nc: hello\nd: true\ne: [1, 2.5]\n");
  EXPECT_EQ(m.get<int>("a").value(), 3);
  EXPECT_DOUBLE_EQ(m.get<double>("b").value(), 2.5);
  EXPECT_EQ(m.get<std::string>("c").value(), "hello");
  EXPECT_TRUE(m.get<bool>("d").value());
  EXPECT_EQ(m.get<std::vector<double>>("e").value(), (std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(m.get_or<int>("missing", 7).value(), 7);
  EXPECT_TRUE(m.finish().has_value());
}

TEST(YamlMapTest, UnknownKeyIsRejectedWithItsLine) {
  YamlMap m = parse_map("known: 1\n\nmispelt: 2\n");
  ASSERT_TRUE(m.get<int>("known").has_value());
  auto done = m.finish();
  ASSERT_FALSE(done.has_value());
  EXPECT_EQ(done.error().code, ConfigError::kUnknownKey);
  EXPECT_NE(done.error().message.find("test.yaml:3"), std::string::npos) << done.error().message;
  EXPECT_NE(done.error().message.find("mispelt"), std::string::npos);
}

TEST(YamlMapTest, WrongTypeNamesKeyLineAndExpectedType) {
  YamlMap m = parse_map("x: 1\ncount: 1.5\nname: [a]\nflag: maybe\n");
  auto count = m.get<int>("count");
  ASSERT_FALSE(count.has_value());
  EXPECT_EQ(count.error().code, ConfigError::kWrongType);
  EXPECT_NE(count.error().message.find("test.yaml:2"), std::string::npos) << count.error().message;
  EXPECT_NE(count.error().message.find("integer"), std::string::npos);
  EXPECT_EQ(m.get<std::string>("name").error().code, ConfigError::kWrongType);
  EXPECT_EQ(m.get<bool>("flag").error().code, ConfigError::kWrongType);
  EXPECT_EQ(m.get<double>("x").value(), 1.0);  // an integer is a valid number
}

TEST(YamlMapTest, MissingRequiredKeyIsNamed) {
  YamlMap m = parse_map("a: 1\n");
  auto b = m.get<double>("b");
  ASSERT_FALSE(b.has_value());
  EXPECT_EQ(b.error().code, ConfigError::kMissingKey);
  EXPECT_NE(b.error().message.find("'b'"), std::string::npos);
}

TEST(YamlMapTest, NestedMapsReportDottedPaths) {
  YamlMap m = parse_map("outer:\n  inner: 1\n  typo: 2\n");
  auto outer = m.map("outer");
  ASSERT_TRUE(outer.has_value());
  ASSERT_TRUE(outer->get<int>("inner").has_value());
  auto done = outer->finish();
  ASSERT_FALSE(done.has_value());
  EXPECT_NE(done.error().message.find("outer.typo"), std::string::npos) << done.error().message;
}

TEST(YamlMapTest, RangeCheckReportsBounds) {
  YamlMap m = parse_map("particles: 0\n");
  const int v = m.get<int>("particles").value();
  auto r = check_range(m, "particles", v, 1, 1000);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ConfigError::kOutOfRange);
  EXPECT_NE(r.error().message.find("[1, 1000]"), std::string::npos) << r.error().message;
}

TEST(YamlParseTest, SyntaxErrorHasLineAndColumn) {
  auto doc = parse_yaml("a: [1, 2\nb: 3\n", "bad.yaml");
  ASSERT_FALSE(doc.has_value());
  EXPECT_EQ(doc.error().code, ConfigError::kSyntax);
  EXPECT_EQ(doc.error().message.rfind("bad.yaml:", 0), 0u) << doc.error().message;
}

TEST(YamlParseTest, MissingFileIsReported) {
  auto doc = load_yaml_file("/nonexistent/vantage.yaml");
  ASSERT_FALSE(doc.has_value());
  EXPECT_EQ(doc.error().code, ConfigError::kFileNotFound);
}

}  // namespace
}  // namespace vantage
