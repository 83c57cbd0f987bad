#include <gtest/gtest.h>
#include <sensor_msgs/msg/laser_scan.hpp>
#include <std_msgs/msg/string.hpp>
#include <tf2_msgs/msg/tf_message.hpp>
#include <yaml-cpp/yaml.h>

#include <geometry_msgs/msg/twist.hpp>

#include <vantage/serialization/cdr_codec.hpp>
#include <vantage/serialization/interface_registry.hpp>

namespace vantage {
namespace {

std::vector<std::uint8_t> serialize(const TypeOps& ops, const void* message) {
  std::vector<std::uint8_t> out(ops.serialized_size(message));
  std::size_t length = 0;
  EXPECT_TRUE(ops.serialize(message, out.data(), out.size(), &length));
  out.resize(length);
  return out;
}

TEST(WireFormatTest, StringMatchesTheRosbag2Bytes) {
  // std_msgs/String "Hello, world! 0" as stored by rosbag2's talker test bag.
  std_msgs::msg::String m;
  m.data("Hello, world! 0");
  const std::vector<std::uint8_t> expected = {0x00, 0x01, 0x00, 0x00, 0x10, 0x00, 0x00, 0x00, 'H',
                                              'e',  'l',  'l',  'o',  ',',  ' ',  'w',  'o',  'r',
                                              'l',  'd',  '!',  ' ',  '0',  0x00};
  EXPECT_EQ(serialize(type_ops<std_msgs::msg::String>(), &m), expected);
}

TEST(WireFormatTest, LaserScanLayoutIsXcdr1LittleEndian) {
  sensor_msgs::msg::LaserScan scan;
  scan.header().stamp().sec(1700000000);
  scan.header().stamp().nanosec(123456789);
  scan.header().frame_id("laser");
  scan.ranges({1.0f, 2.0f});
  scan.intensities({3.0f});
  const auto bytes = serialize(type_ops<sensor_msgs::msg::LaserScan>(), &scan);
  ASSERT_EQ(bytes.size(), 72u);
  const std::vector<std::uint8_t> head = {0x00, 0x01, 0x00, 0x00, 0x00, 0xf1, 0x53, 0x65,
                                          0x15, 0xcd, 0x5b, 0x07, 0x06, 0x00, 0x00, 0x00,
                                          'l',  'a',  's',  'e',  'r',  0x00, 0x00, 0x00};
  EXPECT_TRUE(std::equal(head.begin(), head.end(), bytes.begin()));
  // After 7 floats (28 bytes) the ranges sequence: count 2.
  EXPECT_EQ(bytes[24 + 28], 2);
}

TEST(WireFormatTest, TypeNamesFollowRmwFastrtps) {
  EXPECT_EQ(type_ops<sensor_msgs::msg::LaserScan>().dds_type, "sensor_msgs::msg::dds_::LaserScan_");
  EXPECT_EQ(type_ops<sensor_msgs::msg::LaserScan>().ros_type, "sensor_msgs/msg/LaserScan");
  EXPECT_NE(find_message_type("tf2_msgs/msg/TFMessage"), nullptr);
  EXPECT_EQ(find_message_type("nope/msg/Nope"), nullptr);
}

TEST(CdrCodecTest, YamlLooksLikeRos2TopicEcho) {
  tf2_msgs::msg::TFMessage tf;
  geometry_msgs::msg::TransformStamped t;
  t.header().frame_id("map");
  t.child_frame_id("odom");
  t.transform().translation().x(1.5);
  t.transform().rotation().w(1.0);
  tf.transforms({t, t});
  const auto bytes = serialize(type_ops<tf2_msgs::msg::TFMessage>(), &tf);
  auto def = idl::find_struct("tf2_msgs::msg::dds_::TFMessage_");
  ASSERT_TRUE(def.has_value()) << def.error().message;
  auto yaml = idl::to_yaml(**def, bytes.data(), bytes.size());
  ASSERT_TRUE(yaml.has_value()) << yaml.error().message;
  const std::string expected_start =
      "transforms:\n"
      "- header:\n"
      "    stamp:\n"
      "      sec: 0\n"
      "      nanosec: 0\n"
      "    frame_id: map\n"
      "  child_frame_id: odom\n"
      "  transform:\n"
      "    translation:\n"
      "      x: 1.5\n"
      "      y: 0.0\n";
  EXPECT_EQ(yaml->substr(0, expected_start.size()), expected_start) << *yaml;
}

TEST(CdrCodecTest, LongArraysAreTruncatedLikeRos2) {
  sensor_msgs::msg::LaserScan scan;
  scan.ranges(std::vector<float>(1081, 2.5f));
  const auto bytes = serialize(type_ops<sensor_msgs::msg::LaserScan>(), &scan);
  auto def = idl::find_struct("sensor_msgs::msg::dds_::LaserScan_");
  ASSERT_TRUE(def.has_value());
  idl::YamlOptions o;
  o.truncate_length = 3;
  auto yaml = idl::to_yaml(**def, bytes.data(), bytes.size(), o);
  ASSERT_TRUE(yaml.has_value());
  EXPECT_NE(yaml->find("ranges:\n- 2.5\n- 2.5\n- 2.5\n- '...'\nintensities: []\n"), std::string::npos)
      << *yaml;
  o.no_arrays = true;
  yaml = idl::to_yaml(**def, bytes.data(), bytes.size(), o);
  EXPECT_NE(yaml->find("ranges: '<sequence type: float, length: 1081>'"), std::string::npos) << *yaml;
}

TEST(CdrCodecTest, ValidationRejectsMalformedSamples) {
  sensor_msgs::msg::LaserScan scan;
  scan.ranges(std::vector<float>(10, 1.0f));
  auto bytes = serialize(type_ops<sensor_msgs::msg::LaserScan>(), &scan);
  auto def = idl::find_struct("sensor_msgs::msg::dds_::LaserScan_");
  ASSERT_TRUE(def.has_value());
  EXPECT_TRUE(idl::validate(**def, bytes.data(), bytes.size()).has_value());

  auto bad_header = bytes;
  bad_header[0] = 0x0a;
  bad_header[1] = 0x82;
  EXPECT_EQ(idl::validate(**def, bad_header.data(), bad_header.size()).error().code,
            idl::CdrError::kBadEncapsulation);

  auto truncated = bytes;
  truncated.resize(bytes.size() - 5);
  EXPECT_FALSE(idl::validate(**def, truncated.data(), truncated.size()).has_value());

  auto huge = bytes;  // the ranges count claims two billion floats
  const std::size_t count_offset = 4 + 8 + 4 + 4 + 28;  // header, stamp, frame_id "", 7 floats
  huge[count_offset + 3] = 0x7f;
  auto r = idl::validate(**def, huge.data(), huge.size());
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, idl::CdrError::kBadLength);
  EXPECT_NE(r.error().message.find("ranges"), std::string::npos) << r.error().message;

  // The type operations refuse them too, without throwing.
  const TypeOps& ops = type_ops<sensor_msgs::msg::LaserScan>();
  sensor_msgs::msg::LaserScan out;
  EXPECT_FALSE(ops.deserialize(huge.data(), huge.size(), &out));
  EXPECT_FALSE(ops.deserialize(bad_header.data(), bad_header.size(), &out));
  EXPECT_TRUE(ops.deserialize(bytes.data(), bytes.size(), &out));
  EXPECT_EQ(out.ranges().size(), 10u);
}

TEST(CdrEncoderTest, YamlValuesEncodeToTheGeneratedLayout) {
  auto def = idl::find_struct("geometry_msgs::msg::dds_::Twist_");
  ASSERT_TRUE(def.has_value());
  auto bytes = idl::from_yaml(**def, YAML::Load("{linear: {x: 0.5}, angular: {z: -1.5}}"));
  ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
  geometry_msgs::msg::Twist twist;
  ASSERT_TRUE(type_ops<geometry_msgs::msg::Twist>().deserialize(bytes->data(), bytes->size(), &twist));
  EXPECT_EQ(twist.linear().x(), 0.5);
  EXPECT_EQ(twist.linear().y(), 0.0);
  EXPECT_EQ(twist.angular().z(), -1.5);
}

TEST(CdrEncoderTest, LeftOutFieldsTakeTheirIdlDefaults) {
  auto def = idl::find_struct("geometry_msgs::msg::dds_::Quaternion_");
  ASSERT_TRUE(def.has_value());
  auto bytes = idl::from_yaml(**def, YAML::Load("{}"));
  ASSERT_TRUE(bytes.has_value());
  geometry_msgs::msg::Quaternion q;
  ASSERT_TRUE(type_ops<geometry_msgs::msg::Quaternion>().deserialize(bytes->data(), bytes->size(), &q));
  EXPECT_EQ(q.w(), 1.0);
  EXPECT_EQ(q.x(), 0.0);
}

TEST(CdrEncoderTest, SequencesStringsAndNestedStructs) {
  auto def = idl::find_struct("sensor_msgs::msg::dds_::LaserScan_");
  ASSERT_TRUE(def.has_value());
  auto bytes = idl::from_yaml(**def, YAML::Load("{header: {frame_id: laser}, ranges: [1.5, 2.5]}"));
  ASSERT_TRUE(bytes.has_value()) << bytes.error().message;
  sensor_msgs::msg::LaserScan scan;
  ASSERT_TRUE(type_ops<sensor_msgs::msg::LaserScan>().deserialize(bytes->data(), bytes->size(), &scan));
  EXPECT_EQ(scan.header().frame_id(), "laser");
  EXPECT_EQ(scan.ranges(), (std::vector<float>{1.5f, 2.5f}));
}

TEST(CdrEncoderTest, UnknownFieldsAndBadValuesAreNamed) {
  auto def = idl::find_struct("geometry_msgs::msg::dds_::Twist_");
  ASSERT_TRUE(def.has_value());
  auto unknown = idl::from_yaml(**def, YAML::Load("{linear: {q: 1}}"));
  ASSERT_FALSE(unknown.has_value());
  EXPECT_NE(unknown.error().message.find("linear.q"), std::string::npos) << unknown.error().message;
  auto bad = idl::from_yaml(**def, YAML::Load("{linear: {x: fast}}"));
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("linear.x"), std::string::npos) << bad.error().message;
  auto range_def = idl::find_struct("sensor_msgs::msg::dds_::RegionOfInterest_");
  auto negative = idl::from_yaml(**range_def, YAML::Load("{x_offset: -1}"));
  EXPECT_FALSE(negative.has_value());
}

TEST(CdrCodecTest, EverySchemaParses) {
  for (const TypeOps* ops : all_message_types()) {
    auto def = idl::find_struct(ops->dds_type);
    EXPECT_TRUE(def.has_value()) << ops->dds_type << ": " << def.error().message;
  }
}

}  // namespace
}  // namespace vantage
