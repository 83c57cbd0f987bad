// A malformed sample from any participant on the domain must never take a subscriber down.

#include <random>
#include <thread>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <sensor_msgs/msg/LaserScanPubSubTypes.h>
#include <sensor_msgs/msg/laser_scan.hpp>

#include <vantage/executor.hpp>
#include <vantage/generic_publisher.hpp>
#include <vantage/node.hpp>

#include "test_support.hpp"

namespace vantage {
namespace {

using sensor_msgs::msg::LaserScan;
using testing::make_context;
using testing::unique_topic;
using testing::wait_for;

std::vector<std::uint8_t> valid_scan_bytes() {
  LaserScan scan;
  scan.header().frame_id("laser");
  scan.ranges(std::vector<float>(1081, 3.0f));
  const TypeOps& ops = type_ops<LaserScan>();
  std::vector<std::uint8_t> out(ops.serialized_size(&scan));
  std::size_t n = 0;
  EXPECT_TRUE(ops.serialize(&scan, out.data(), out.size(), &n));
  out.resize(n);
  return out;
}

// The rogue samples: a bad encapsulation header (what aborts fastddsgen 2.3 code), truncations,
// lengths far beyond the payload, and random bytes behind a valid header.
std::vector<std::vector<std::uint8_t>> rogue_samples() {
  const auto valid = valid_scan_bytes();
  std::vector<std::vector<std::uint8_t>> out;
  auto bad_header = valid;
  bad_header[0] = 0x0a;
  bad_header[1] = 0x82;
  out.push_back(bad_header);
  for (std::size_t cut : {5u, 17u, 40u, 100u}) out.emplace_back(valid.begin(), valid.begin() + cut);
  auto huge_string = valid;  // frame_id length: 2 GB
  huge_string[4 + 8 + 3] = 0x7f;
  out.push_back(huge_string);
  auto huge_sequence = valid;  // ranges count: 2 billion floats
  huge_sequence[4 + 8 + 4 + 8 + 28 + 3] = 0x7f;
  out.push_back(huge_sequence);
  std::mt19937 rng(12345);
  for (int i = 0; i < 200; ++i) {
    std::vector<std::uint8_t> random(4 + rng() % 300);
    for (auto& b : random) b = static_cast<std::uint8_t>(rng());
    random[0] = 0x00;
    random[1] = 0x01;  // past the header check, into the body
    out.push_back(random);
  }
  return out;
}

TEST(MalformedSampleTest, SubscriberSurvivesRogueSamplesAndCountsThem) {
  auto victim_context = make_context();
  auto rogue_context = make_context();
  NodeOptions vo;
  vo.context = victim_context;
  vo.start_parameter_services = false;
  Node victim("victim", vo);
  std::atomic<int> delivered{0};
  std::atomic<int> delivered_valid{0};
  const std::string topic = unique_topic("scan");
  auto sub = victim.create_subscription<LaserScan>(topic, QoS::default_qos().keep_last(1000),
                                                   [&](const LaserScan& s) {
                                                     ++delivered;
                                                     if (s.ranges().size() == 1081) ++delivered_valid;
                                                   });
  SingleThreadedExecutor executor(victim_context);
  executor.add_node(victim);
  std::thread spinner([&] { executor.spin(); });

  NodeOptions ro;
  ro.context = rogue_context;
  ro.start_parameter_services = false;
  Node rogue("rogue", ro);
  GenericPublisher raw(rogue, topic, "sensor_msgs::msg::dds_::LaserScan_",
                       QoS::default_qos().keep_last(1000));
  ASSERT_TRUE(wait_for([&] { return raw.subscription_count() > 0; }));

  const auto samples = rogue_samples();
  int expected_rejections = 0;
  const TypeOps& ops = type_ops<LaserScan>();
  for (const auto& s : samples) {
    LaserScan scratch;
    if (!ops.deserialize(s.data(), s.size(), &scratch)) ++expected_rejections;
    ASSERT_TRUE(raw.publish(s));
  }
  ASSERT_TRUE(raw.publish(valid_scan_bytes()));
  const int total = static_cast<int>(samples.size()) + 1;
  const bool all_arrived = wait_for(
      [&] { return delivered.load() + static_cast<int>(sub->rejected_count()) >= total; },
      std::chrono::seconds(10));
  executor.cancel();
  spinner.join();
  EXPECT_TRUE(all_arrived) << "delivered " << delivered << ", rejected " << sub->rejected_count();
  EXPECT_GE(expected_rejections, 7);
  EXPECT_EQ(static_cast<int>(sub->rejected_count()), expected_rejections);
  EXPECT_EQ(delivered.load(), total - expected_rejections);
  EXPECT_EQ(delivered_valid.load(), 1);
}

TEST(MalformedSampleTest, GeneratedTypeSupportRejectsABadHeaderInsteadOfAborting) {
  // fastddsgen's own type support (for code using Fast DDS directly) is built with its
  // deserializer widened to every Fast CDR exception.
  sensor_msgs::msg::dds_::LaserScan_PubSubType support;
  auto valid = valid_scan_bytes();
  for (auto bytes : {valid, std::vector<std::uint8_t>(valid.begin(), valid.begin() + 30)}) {
    bytes[0] = 0x0a;
    bytes[1] = 0x82;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
    std::memcpy(payload.data, bytes.data(), bytes.size());
    payload.length = static_cast<std::uint32_t>(bytes.size());
    LaserScan out;
    EXPECT_FALSE(support.deserialize(&payload, &out));
  }
}

}  // namespace
}  // namespace vantage
