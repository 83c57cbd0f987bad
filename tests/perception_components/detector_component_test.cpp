// The Detector component on panoramas of a simulated room: the saliency back-end finds a
// coloured object where it stands, the sim back-end puts each object's box where its world box
// projects using only the ground truth of the panorama's capture window, and bad parameters are
// refused.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/convert/geometry.hpp>
#include <vantage/executor.hpp>
#include <vantage/mapping/convert/panorama.hpp>

#include "panorama_scene.hpp"
#include <vantage_msgs/msg/objects_in_view.hpp>
#include <vantage_msgs/msg/panorama.hpp>
#include <vision_msgs/msg/detection2_d_array.hpp>

namespace vantage::perception {
namespace {

using vision_msgs::msg::Detection2DArray;

const Pose2 kRobot{3.0, 2.5, 0.3};

sim::SimObject red_chair() {
  return testing::box_object("red_chair", "chair", {4.6, 3.4}, {kRobot.x, kRobot.y}, 0.5, 0.5, 0.8,
                             {220, 30, 30});
}
sim::SimObject grey_tv() {
  return testing::box_object("grey_tv", "tv", {1.5, 1.4}, {kRobot.x, kRobot.y}, 0.6, 0.3, 0.7,
                             {150, 150, 150});
}

// Rendered once for the whole binary: rendering a turn is the slow part.
const testing::RenderedPanorama& chair_scene() {
  static const testing::RenderedPanorama scene = testing::render_panorama(
      testing::room(6.0, 5.0, {red_chair()}), kRobot, Time::from_seconds(10.0), 3);
  return scene;
}
const testing::RenderedPanorama& two_object_scene() {
  static const testing::RenderedPanorama scene = testing::render_panorama(
      testing::room(6.0, 5.0, {red_chair(), grey_tv()}), kRobot, Time::from_seconds(20.0), 4);
  return scene;
}

// Feeds panoramas and ground truth to a detector and records what it publishes.
struct Bench {
  explicit Bench(const testing::Parameters& parameters)
      : context(testing::make_context()),
        feeder("feeder", testing::node_options(context)),
        executor({.clock_publish_period = Duration(0)}, context) {
    detector = testing::make_component("vantage::perception::DetectorNode", context, parameters);
    panoramas =
        feeder.create_publisher<vantage_msgs::msg::Panorama>("/panorama", QoS::default_qos());
    truth = feeder.create_publisher<vantage_msgs::msg::ObjectsInView>(
        "/ground_truth/objects_in_view", QoS::default_qos());
    detections = feeder.create_subscription<Detection2DArray>(
        "/detections", QoS::default_qos(),
        [this](const Detection2DArray& m) { received.push_back(m); });
    executor.add_node(feeder);
    if (detector) executor.add_node(*detector);
    step();
  }
  void step() { executor.run_until(executor.now() + std::chrono::milliseconds(10)); }
  void send(const vantage_msgs::msg::ObjectsInView& m) {
    truth->publish(m);
    step();
  }
  void send(const vantage_msgs::msg::Panorama& m) {
    panoramas->publish(m);
    step();
  }

  std::shared_ptr<Context> context;
  Node feeder;
  SimulationExecutor executor;
  std::unique_ptr<Node> detector;
  std::shared_ptr<Publisher<vantage_msgs::msg::Panorama>> panoramas;
  std::shared_ptr<Publisher<vantage_msgs::msg::ObjectsInView>> truth;
  std::shared_ptr<Subscription<Detection2DArray>> detections;
  std::vector<Detection2DArray> received;
};

double box_left(const vision_msgs::msg::Detection2D& d) {
  return d.bbox().center().position().x() - 0.5 * d.bbox().size_x();
}
double box_right(const vision_msgs::msg::Detection2D& d) {
  return d.bbox().center().position().x() + 0.5 * d.bbox().size_x();
}
double box_top(const vision_msgs::msg::Detection2D& d) {
  return d.bbox().center().position().y() - 0.5 * d.bbox().size_y();
}
double box_bottom(const vision_msgs::msg::Detection2D& d) {
  return d.bbox().center().position().y() + 0.5 * d.bbox().size_y();
}

void expect_same_header(const Detection2DArray& got, const vantage_msgs::msg::Panorama& panorama) {
  EXPECT_EQ(got.header().frame_id(), panorama.header().frame_id());
  EXPECT_EQ(convert::from_msg(got.header().stamp()), convert::from_msg(panorama.header().stamp()));
  std::set<std::string> ids;
  for (const auto& d : got.detections()) {
    EXPECT_TRUE(ids.insert(d.id()).second) << "duplicate id " << d.id();
    EXPECT_EQ(d.id().rfind(std::to_string(panorama.capture_id()) + "-", 0), 0u) << d.id();
  }
}

TEST(DetectorComponentTest, SaliencyFindsTheColouredObjectWhereItStands) {
  const testing::RenderedPanorama& scene = chair_scene();
  Bench bench({{"backend", std::string("saliency")}});
  ASSERT_TRUE(bench.detector);
  bench.send(scene.message);
  ASSERT_EQ(bench.received.size(), 1u);
  const Detection2DArray& got = bench.received.front();
  expect_same_header(got, scene.message);
  ASSERT_FALSE(got.detections().empty());

  const auto [first, last] =
      testing::object_columns(red_chair(), scene.panorama.pose, scene.panorama.projection);
  const double horizon_row = scene.panorama.projection.top / scene.panorama.projection.step();
  // Every detection is on the chair (the plain walls, floor and corners are not salient), and
  // one of them is the chair itself: the blob at 70% of the chair's saliency peak and its
  // segment. (The 60% blob also takes in the chair's surround, and some floor with it.)
  double best_iou = 0.0;
  for (const auto& d : got.detections()) {
    const double overlap = std::min(box_right(d), last) - std::max(box_left(d), first);
    const double joint = std::max(box_right(d), last) - std::min(box_left(d), first);
    EXPECT_GT(overlap, 0.0) << "a detection off the chair: columns [" << box_left(d) << ", "
                            << box_right(d) << "), chair [" << first << ", " << last << ")";
    best_iou = std::max(best_iou, overlap / joint);
    ASSERT_EQ(d.results().size(), 1u);
    EXPECT_EQ(d.results()[0].hypothesis().class_id(), "object");
    EXPECT_GT(d.results()[0].hypothesis().score(), 120.0 / 255.0 - 1e-9);
    EXPECT_GE(box_top(d), 0.0);
    EXPECT_LE(box_bottom(d), scene.panorama.projection.rows + 1e-9);
    EXPECT_LT(box_top(d), horizon_row);
    EXPECT_GT(box_bottom(d), horizon_row);
  }
  EXPECT_GT(best_iou, 0.85) << "no detection is the chair alone";
}

TEST(DetectorComponentTest, SaliencyOnAUniformPanoramaPublishesAnEmptyArray) {
  testing::RenderedPanorama blank = chair_scene();
  blank.panorama.rgb.setTo(cv::Scalar(128, 128, 128));
  auto message = convert::to_message(blank.panorama, 9);
  ASSERT_TRUE(message);
  Bench bench({{"backend", std::string("saliency")},
               {"tiling.tile_columns", std::int64_t{480}},
               {"tiling.overlap_columns", std::int64_t{60}}});
  ASSERT_TRUE(bench.detector);
  bench.send(*message);
  ASSERT_EQ(bench.received.size(), 1u);
  EXPECT_TRUE(bench.received.front().detections().empty());
  expect_same_header(bench.received.front(), *message);
}

const testing::Parameters kPerfectSim = {{"backend", std::string("sim")},
                                         {"sim.max_probability", 1.0},
                                         {"sim.box_jitter", 0.0},
                                         {"sim.false_positives_per_frame", 0.0}};

TEST(DetectorComponentTest, SimBoxesAreWhereTheWorldBoxesProjectIntoThePanorama) {
  const testing::RenderedPanorama& scene = two_object_scene();
  Bench bench(kPerfectSim);
  ASSERT_TRUE(bench.detector);
  for (const auto& frame : scene.ground_truth) bench.send(frame);
  bench.send(scene.message);
  ASSERT_EQ(bench.received.size(), 1u);
  const Detection2DArray& got = bench.received.front();
  expect_same_header(got, scene.message);
  ASSERT_EQ(got.detections().size(), 2u);

  const mapping::CylindricalProjection& p = scene.panorama.projection;
  const double horizon_row = p.top / p.step();  // box coordinate of elevation 0
  std::map<std::string, const vision_msgs::msg::Detection2D*> by_class;
  for (const auto& d : got.detections()) {
    ASSERT_EQ(d.results().size(), 1u);
    by_class[d.results()[0].hypothesis().class_id()] = &d;
    // A full view in range and head-on: the model's probability is max_probability.
    EXPECT_NEAR(d.results()[0].hypothesis().score(), 1.0, 1e-9);
  }
  for (const sim::SimObject& object : {red_chair(), grey_tv()}) {
    ASSERT_TRUE(by_class.contains(object.object_class)) << object.object_class;
    const auto& d = *by_class.at(object.object_class);
    const auto [first, last] = testing::object_columns(object, scene.panorama.pose, p);
    EXPECT_NEAR(box_left(d), first, 1e-6) << object.name;
    EXPECT_NEAR(box_right(d), last, 1e-6) << object.name;
    // 0.8 m and 0.7 m tall from the floor, the camera at 0.45 m: the box straddles the horizon.
    EXPECT_LT(box_top(d), horizon_row);
    EXPECT_GT(box_bottom(d), horizon_row);
    EXPECT_GE(box_top(d), 0.0);
    EXPECT_LE(box_bottom(d), p.rows + 1e-9);
  }
}

TEST(DetectorComponentTest, SimUsesOnlyTheGroundTruthOfTheCaptureWindow) {
  const testing::RenderedPanorama& scene = chair_scene();
  Bench bench(kPerfectSim);
  ASSERT_TRUE(bench.detector);
  // A person seen just before the capture began and one just after it ended: not in this
  // panorama's frames.
  const Time begin = convert::from_msg(scene.message.header().stamp());
  const Time end = convert::from_msg(scene.message.end_stamp());
  for (const Time t : {begin - from_seconds(0.05), end + from_seconds(0.05)}) {
    vantage_msgs::msg::ObjectsInView outside = scene.ground_truth.front();
    outside.header().stamp(convert::to_time_msg(t));
    ASSERT_FALSE(outside.objects().empty());
    for (auto& o : outside.objects()) {
      o.id("person_outside");
      o.class_name("person");
    }
    bench.send(outside);
  }
  // Frames arrive in any order.
  for (auto it = scene.ground_truth.rbegin(); it != scene.ground_truth.rend(); ++it) {
    bench.send(*it);
  }
  bench.send(scene.message);
  ASSERT_EQ(bench.received.size(), 1u);
  const auto& detections = bench.received.front().detections();
  ASSERT_EQ(detections.size(), 1u);
  EXPECT_EQ(detections[0].results()[0].hypothesis().class_id(), "chair");
}

TEST(DetectorComponentTest, SimPanoramaBeforeItsGroundTruthWaitsForIt) {
  const testing::RenderedPanorama& scene = chair_scene();
  testing::Parameters parameters = kPerfectSim;
  parameters.emplace_back("sim.ground_truth_wait", 5.0);
  Bench bench(parameters);
  ASSERT_TRUE(bench.detector);
  bench.send(scene.message);
  for (std::size_t i = 0; i + 1 < scene.ground_truth.size(); ++i) {
    bench.send(scene.ground_truth[i]);
  }
  EXPECT_TRUE(bench.received.empty()) << "the last frame's ground truth is still to come";
  bench.send(scene.ground_truth.back());
  ASSERT_EQ(bench.received.size(), 1u);
  ASSERT_EQ(bench.received.front().detections().size(), 1u);
  EXPECT_EQ(bench.received.front().detections()[0].results()[0].hypothesis().class_id(), "chair");
}

TEST(DetectorComponentTest, SimWithoutGroundTruthDetectsNothingOnceTheWaitIsOver) {
  const testing::RenderedPanorama& scene = chair_scene();
  Bench bench(kPerfectSim);  // sim.ground_truth_wait 1 s
  ASSERT_TRUE(bench.detector);
  bench.send(scene.message);
  bench.executor.run_until(bench.executor.now() + from_seconds(0.8));
  EXPECT_TRUE(bench.received.empty());
  bench.executor.run_until(bench.executor.now() + from_seconds(0.4));
  ASSERT_EQ(bench.received.size(), 1u);
  EXPECT_TRUE(bench.received.front().detections().empty());
  expect_same_header(bench.received.front(), scene.message);
}

TEST(DetectorComponentTest, TilingChangesWhileItRunsTheDetectorDoesNot) {
  const testing::RenderedPanorama& scene = chair_scene();
  Bench bench({{"backend", std::string("saliency")}});
  ASSERT_TRUE(bench.detector);
  ParameterStore& parameters = bench.detector->parameters();
  ASSERT_TRUE(parameters.set("tiling.tile_columns", ParameterValue(std::int64_t{720})).successful);
  ASSERT_TRUE(
      parameters.set("tiling.overlap_columns", ParameterValue(std::int64_t{120})).successful);
  // Tiles must overlap less than their width.
  EXPECT_FALSE(
      parameters.set("tiling.overlap_columns", ParameterValue(std::int64_t{720})).successful);
  EXPECT_FALSE(parameters.set("tiling.tile_columns", ParameterValue(std::int64_t{-1})).successful);
  // The back-end and its options are fixed once the detector is built.
  EXPECT_FALSE(parameters.set("backend", ParameterValue(std::string("sim"))).successful);
  EXPECT_FALSE(parameters.set("saliency.center_sigma", ParameterValue(5.0)).successful);

  bench.send(scene.message);
  ASSERT_EQ(bench.received.size(), 1u);
  expect_same_header(bench.received.front(), scene.message);
  const auto [first, last] =
      testing::object_columns(red_chair(), scene.panorama.pose, scene.panorama.projection);
  bool on_chair = false;
  for (const auto& d : bench.received.front().detections()) {
    on_chair = on_chair || (box_left(d) < last && box_right(d) > first);
  }
  EXPECT_TRUE(on_chair) << "no detection on the chair with tiles of 720 columns";
}

TEST(DetectorComponentTest, BadParametersAreConfigurationErrors) {
  auto context = testing::make_context();
  const auto unknown = testing::configuration_errors("vantage::perception::DetectorNode", context,
                                                     {{"backend", std::string("yolo")}});
  ASSERT_FALSE(unknown.empty());
  EXPECT_NE(unknown.front().find("yolo"), std::string::npos) << unknown.front();

  const auto inverted = testing::configuration_errors(
      "vantage::perception::DetectorNode", context,
      {{"backend", std::string("sim")}, {"sim.distance_full", 5.0}, {"sim.distance_zero", 3.0}});
  EXPECT_FALSE(inverted.empty());

  const auto names = testing::fresh_folder("dnn_names") / "coco.names";
  std::ofstream(names) << "person\nchair\n";
  const auto no_model =
      testing::configuration_errors("vantage::perception::DetectorNode", context,
                                    {{"backend", std::string("dnn")},
                                     {"dnn.model", std::string("/nonexistent/model.onnx")},
                                     {"dnn.class_names", names.string()}});
  ASSERT_FALSE(no_model.empty());
  EXPECT_NE(no_model.front().find("/nonexistent/model.onnx"), std::string::npos)
      << no_model.front();
}

}  // namespace
}  // namespace vantage::perception
