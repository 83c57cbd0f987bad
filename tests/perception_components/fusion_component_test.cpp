// The Fusion component: panoramas of a simulated room through the sim Detector into the 3D
// object map (two panoramas of one object give one object with two views, objects.json is
// written, the label uncertainty is published), and on a hand-made panorama the matching of
// detections to panoramas by stamp, the frame check and the uncertainty grid's geometry.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/convert/geometry.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/executor.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/perception/convert/detection.hpp>

#include "panorama_scene.hpp"
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <vantage_msgs/msg/fused_objects.hpp>
#include <vantage_msgs/msg/objects_in_view.hpp>
#include <vantage_msgs/msg/panorama.hpp>
#include <vision_msgs/msg/detection2_d_array.hpp>
#include <vision_msgs/msg/detection3_d_array.hpp>

namespace vantage::perception {
namespace {

using nav_msgs::msg::OccupancyGrid;
using vantage_msgs::msg::FusedObjects;
using vision_msgs::msg::Detection2DArray;
using vision_msgs::msg::Detection3DArray;

// Records what the fusion publishes.
struct Outputs {
  explicit Outputs(Node& node) {
    objects = node.create_subscription<Detection3DArray>(
        "/objects", QoS::latched().keep_last(10),
        [this](const Detection3DArray& m) { object_log.push_back(m); });
    fused = node.create_subscription<FusedObjects>(
        "/objects/fused", QoS::latched().keep_last(10),
        [this](const FusedObjects& m) { fused_log.push_back(m); });
    uncertainty = node.create_subscription<OccupancyGrid>(
        "/label_uncertainty", QoS::latched().keep_last(10),
        [this](const OccupancyGrid& m) { uncertainty_log.push_back(m); });
  }
  std::shared_ptr<Subscription<Detection3DArray>> objects;
  std::shared_ptr<Subscription<FusedObjects>> fused;
  std::shared_ptr<Subscription<OccupancyGrid>> uncertainty;
  std::vector<Detection3DArray> object_log;
  std::vector<FusedObjects> fused_log;
  std::vector<OccupancyGrid> uncertainty_log;
};

struct Bench {
  Bench(const testing::Parameters& fusion_parameters, bool with_detector)
      : context(testing::make_context()),
        feeder("feeder", testing::node_options(context)),
        outputs(feeder),
        executor({.clock_publish_period = Duration(0)}, context) {
    fusion = testing::make_component("vantage::perception::FusionNode", context, fusion_parameters);
    if (with_detector) {
      detector = testing::make_component("vantage::perception::DetectorNode", context,
                                         {{"backend", std::string("sim")},
                                          {"sim.max_probability", 1.0},
                                          {"sim.box_jitter", 0.0},
                                          {"sim.false_positives_per_frame", 0.0}});
    }
    panoramas =
        feeder.create_publisher<vantage_msgs::msg::Panorama>("/panorama", QoS::default_qos());
    truth = feeder.create_publisher<vantage_msgs::msg::ObjectsInView>(
        "/ground_truth/objects_in_view", QoS::default_qos());
    detections = feeder.create_publisher<Detection2DArray>("/detections", QoS::default_qos());
    grids = feeder.create_publisher<OccupancyGrid>("/angle_grid/flat", QoS::latched());
    executor.add_node(feeder);
    if (fusion) executor.add_node(*fusion);
    if (detector) executor.add_node(*detector);
    step();
  }
  void step() { executor.run_until(executor.now() + std::chrono::milliseconds(10)); }
  void send(const testing::RenderedPanorama& scene) {
    for (const auto& frame : scene.ground_truth) {
      truth->publish(frame);
      step();
    }
    panoramas->publish(scene.message);
    step();
    step();
  }

  std::shared_ptr<Context> context;
  Node feeder;
  Outputs outputs;
  SimulationExecutor executor;
  std::unique_ptr<Node> fusion;
  std::unique_ptr<Node> detector;
  std::shared_ptr<Publisher<vantage_msgs::msg::Panorama>> panoramas;
  std::shared_ptr<Publisher<vantage_msgs::msg::ObjectsInView>> truth;
  std::shared_ptr<Publisher<Detection2DArray>> detections;
  std::shared_ptr<Publisher<OccupancyGrid>> grids;
};

// The room: one chair between two capture points, about 1.7 m and 2 m from them.
const Eigen::Vector2d kChair{3.0, 3.5};
const Pose2 kFirst{2.0, 2.1, 0.0};
const Pose2 kSecond{4.3, 2.0, 2.0};

sim::World chair_room() {
  return testing::room(
      6.0, 5.0,
      {testing::box_object("chair_1", "chair", kChair, {3.1, 2.0}, 0.5, 0.5, 0.8, {40, 90, 200})});
}

const testing::RenderedPanorama& first_view() {
  static const testing::RenderedPanorama scene =
      testing::render_panorama(chair_room(), kFirst, Time::from_seconds(5.0), 1);
  return scene;
}
const testing::RenderedPanorama& second_view() {
  static const testing::RenderedPanorama scene =
      testing::render_panorama(chair_room(), kSecond, Time::from_seconds(30.0), 2);
  return scene;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int value_at(const grid::OccupancyGrid& grid, double x, double y) {
  return grid.value_or(grid.geometry.cell_at({x, y}), -2);
}

TEST(FusionComponentTest, TwoPanoramasOfOneObjectGiveOneObjectWithTwoViews) {
  const auto out = testing::fresh_folder("two_views");
  Bench bench({{"output_directory", out.string()}}, true);
  ASSERT_TRUE(bench.fusion && bench.detector);

  bench.send(first_view());
  ASSERT_FALSE(bench.outputs.fused_log.empty());
  {
    const FusedObjects& after_one = bench.outputs.fused_log.back();
    ASSERT_EQ(after_one.objects().size(), 1u);
    EXPECT_EQ(after_one.objects()[0].capture_ids(), std::vector<std::uint64_t>{1});
  }

  bench.send(second_view());
  ASSERT_GE(bench.outputs.object_log.size(), 2u);
  const Detection3DArray& objects = bench.outputs.object_log.back();
  EXPECT_EQ(objects.header().frame_id(), "map");
  ASSERT_EQ(objects.detections().size(), 1u) << "one chair, seen twice";
  const auto& chair = objects.detections()[0];
  ASSERT_EQ(chair.results().size(), 1u);
  EXPECT_EQ(chair.results()[0].hypothesis().class_id(), "chair");
  EXPECT_GT(chair.results()[0].hypothesis().score(), 0.0);
  EXPECT_LE(chair.results()[0].hypothesis().score(), 1.0);
  // The box holds what the camera saw of the chair (its two visible faces and its top edge).
  const auto& centre = chair.bbox().center().position();
  EXPECT_NEAR(centre.x(), kChair.x(), 0.25);
  EXPECT_NEAR(centre.y(), kChair.y(), 0.25);
  EXPECT_GT(centre.z(), 0.15);
  EXPECT_LT(centre.z(), 0.65);
  EXPECT_LT(chair.bbox().size().x(), 0.9);
  EXPECT_LT(chair.bbox().size().y(), 0.9);
  EXPECT_GT(chair.bbox().size().z(), 0.4);
  EXPECT_LT(chair.bbox().size().z(), 0.9);

  const FusedObjects& fused = bench.outputs.fused_log.back();
  ASSERT_EQ(fused.objects().size(), 1u);
  EXPECT_EQ(fused.objects()[0].id(), chair.id());
  EXPECT_EQ(fused.objects()[0].capture_ids(), (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(fused.objects()[0].detections(), 2u);
  EXPECT_EQ(fused.objects()[0].class_name(), "chair");

  // objects.json: the same object, two views.
  const std::string json = read_file(out / "objects.json");
  EXPECT_NE(json.find("\"class\": \"chair\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"views\": 2"), std::string::npos) << json;
  EXPECT_NE(json.find("\"view_ids\": [1, 2]"), std::string::npos) << json;

  // Label uncertainty: percent in the map frame; seen floor without labels is certain, the
  // margin around what was seen (outside the room) unseen.
  ASSERT_FALSE(bench.outputs.uncertainty_log.empty());
  const OccupancyGrid& msg = bench.outputs.uncertainty_log.back();
  EXPECT_EQ(msg.header().frame_id(), "map");
  auto uncertainty = convert::from_message(msg);
  ASSERT_TRUE(uncertainty) << uncertainty.error().message;
  const grid::GridGeometry& g = uncertainty->geometry;
  int room_cells = 0, room_certain = 0, behind_wall = 0;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const int v = uncertainty->at({x, y});
      ASSERT_GE(v, 0);
      ASSERT_LE(v, 100);
      const Eigen::Vector2d c = g.center({x, y});
      if (c.x() < -0.1 || c.y() < -0.1 || c.x() > 6.1 || c.y() > 5.1) {
        ++behind_wall;
        EXPECT_EQ(v, 100) << "nothing behind the walls was seen, at " << c.transpose();
      } else if (c.x() > 0.2 && c.y() > 0.2 && c.x() < 5.8 && c.y() < 4.8) {
        ++room_cells;
        if (v == 0) ++room_certain;
      }
    }
  }
  EXPECT_GT(behind_wall, 100) << "the map reaches past what was seen";
  ASSERT_GT(room_cells, 0);
  EXPECT_GT(static_cast<double>(room_certain) / room_cells, 0.25)
      << "the floor seen without an object on it is certain";
}

// A hand-made panorama: a cylinder of wall 2 m around (1, 1), and in front of it, 1.2 m away,
// a block covering columns 340..379 and rows 40..79 (whose detection is `block_detection()`).
constexpr int kColumns = 720;

mapping::Panorama block_panorama(Time stamp, const std::string& frame = "map") {
  mapping::Panorama p;
  p.stamp = stamp;
  p.end_stamp = stamp + from_seconds(8.0);
  p.frame_id = frame;
  p.pose = Eigen::Isometry3d::Identity();
  p.pose.translation() = Eigen::Vector3d(1.0, 1.0, 0.45);
  auto projection = mapping::CylindricalProjection::from_fov(kColumns, -0.4, 0.4);
  EXPECT_TRUE(projection);
  p.projection = *projection;
  p.rgb = cv::Mat(p.projection.rows, kColumns, CV_8UC3, cv::Scalar(120, 120, 120));
  p.depth = cv::Mat(p.projection.rows, kColumns, CV_16UC1, cv::Scalar(2000));
  p.depth(cv::Rect(340, 40, 40, 40)).setTo(cv::Scalar(1200));
  p.frame_count = 70;
  return p;
}

vantage_msgs::msg::Panorama to_message(const mapping::Panorama& p, std::uint64_t id) {
  auto m = convert::to_message(p, id);
  EXPECT_TRUE(m) << (m ? "" : m.error().message);
  return std::move(*m);
}

Detection2DArray block_detection(const vantage_msgs::msg::Panorama& panorama) {
  Detection d;
  d.box = {340.0, 40.0, 40.0, 40.0};
  d.class_name = "bottle";
  d.score = 0.9;
  return convert::to_message(std::vector<Detection>{d}, panorama.header(),
                             std::to_string(panorama.capture_id()) + "-");
}

TEST(FusionComponentTest, DetectionsAreMatchedToTheirPanoramaByStampInEitherOrder) {
  Bench bench({}, false);
  ASSERT_TRUE(bench.fusion);
  const auto first = to_message(block_panorama(Time::from_seconds(1.0)), 1);
  const auto second = to_message(block_panorama(Time::from_seconds(20.0)), 2);

  // Detections first, then their panorama.
  bench.detections->publish(block_detection(first));
  bench.step();
  EXPECT_TRUE(bench.outputs.fused_log.empty()) << "nothing to fuse before the panorama";
  bench.panoramas->publish(first);
  bench.step();
  ASSERT_EQ(bench.outputs.fused_log.size(), 1u);
  ASSERT_EQ(bench.outputs.fused_log.back().objects().size(), 1u);
  EXPECT_EQ(bench.outputs.fused_log.back().objects()[0].class_name(), "bottle");

  // Detections whose stamp matches no panorama change nothing; the right ones do.
  Detection2DArray stray = block_detection(second);
  stray.header().stamp(convert::to_time_msg(Time::from_seconds(19.0)));
  bench.panoramas->publish(second);
  bench.step();
  bench.detections->publish(stray);
  bench.step();
  EXPECT_EQ(bench.outputs.fused_log.size(), 1u);
  bench.detections->publish(block_detection(second));
  bench.step();
  ASSERT_EQ(bench.outputs.fused_log.size(), 2u);
  const auto& object = bench.outputs.fused_log.back().objects();
  ASSERT_EQ(object.size(), 1u);
  EXPECT_EQ(object[0].capture_ids(), (std::vector<std::uint64_t>{1, 2}));

  // The block is 1.2 m from (1, 1) along the azimuth of columns 340..379 (centre column 360 =
  // azimuth pi - 360.5 step ~ 0): its near face at x ~ 2.2 m.
  const Detection3DArray& objects = bench.outputs.object_log.back();
  ASSERT_EQ(objects.detections().size(), 1u);
  const auto& c = objects.detections()[0].bbox().center().position();
  EXPECT_NEAR(c.x(), 2.2, 0.1);
  EXPECT_NEAR(c.y(), 1.0, 0.1);
}

TEST(FusionComponentTest, PanoramasOfAnotherFrameAreNotFused) {
  Bench bench({}, false);
  ASSERT_TRUE(bench.fusion);
  const auto odom = to_message(block_panorama(Time::from_seconds(1.0), "odom"), 1);
  bench.panoramas->publish(odom);
  bench.detections->publish(block_detection(odom));
  bench.step();
  bench.step();
  EXPECT_TRUE(bench.outputs.object_log.empty());
  EXPECT_TRUE(bench.outputs.uncertainty_log.empty());
}

TEST(FusionComponentTest, TheUncertaintyMapTakesThePlannersGridOnceOneArrives) {
  Bench bench({{"projection.observe_stride", std::int64_t{1}}}, false);
  ASSERT_TRUE(bench.fusion);
  const auto first = to_message(block_panorama(Time::from_seconds(1.0)), 1);
  bench.panoramas->publish(first);
  bench.detections->publish(block_detection(first));
  bench.step();
  ASSERT_EQ(bench.outputs.uncertainty_log.size(), 1u);
  // Before a grid: what the label map holds (the 2 m wall circle) plus a 1 m margin.
  auto own = convert::from_message(bench.outputs.uncertainty_log.back());
  ASSERT_TRUE(own);
  EXPECT_NEAR(own->geometry.origin.x(), 1.0 - 2.0 - 1.0, 0.1);
  EXPECT_NEAR(own->geometry.max_corner().x(), 1.0 + 2.0 + 1.0, 0.1);

  grid::GridGeometry g;
  g.origin = {-4.0, -3.0};
  g.resolution = 0.1;
  g.width = 100;
  g.height = 80;
  bench.grids->publish(
      convert::to_message(grid::OccupancyGrid(g, grid::kUnknown), Time::from_seconds(2.0), "map"));
  bench.step();
  ASSERT_EQ(bench.outputs.uncertainty_log.size(), 2u) << "republished on the new geometry";
  auto on_grid = convert::from_message(bench.outputs.uncertainty_log.back());
  ASSERT_TRUE(on_grid);
  // The message carries the resolution as float32.
  EXPECT_EQ(on_grid->geometry.width, g.width);
  EXPECT_EQ(on_grid->geometry.height, g.height);
  EXPECT_NEAR(on_grid->geometry.resolution, g.resolution, 1e-6);
  EXPECT_NEAR((on_grid->geometry.origin - g.origin).norm(), 0.0, 1e-6);
  // The wall circle was seen, 2 m from (1, 1); the grid's far corner never.
  EXPECT_EQ(value_at(*on_grid, 1.0 + std::sqrt(2.0), 1.0 + std::sqrt(2.0)), 0);
  EXPECT_EQ(value_at(*on_grid, 5.9, 4.9), 100);
}

TEST(FusionComponentTest, ObjectAndProjectionOptionsChangeWhileItRunsTheLabelMapsDoNot) {
  Bench bench({}, true);
  ASSERT_TRUE(bench.fusion && bench.detector);
  ParameterStore& parameters = bench.fusion->parameters();
  // Objects seen in fewer than two panoramas are left out from now on.
  ASSERT_TRUE(parameters.set("objects.min_views", ParameterValue(std::int64_t{2})).successful);
  bench.send(first_view());
  ASSERT_FALSE(bench.outputs.fused_log.empty());
  EXPECT_TRUE(bench.outputs.fused_log.back().objects().empty());
  bench.send(second_view());
  EXPECT_EQ(bench.outputs.fused_log.back().objects().size(), 1u);

  // A change is checked like a start-up value, the whole set included.
  EXPECT_FALSE(parameters.set("objects.min_views", ParameterValue(std::int64_t{0})).successful);
  EXPECT_FALSE(parameters.set("projection.min_depth", ParameterValue(9.0)).successful);
  EXPECT_TRUE(parameters.set("uncertainty.margin", ParameterValue(2.0)).successful);
  // The label map, the frame and the output folder are fixed when the node starts.
  EXPECT_FALSE(parameters.set("fusion.voxel_size", ParameterValue(0.1)).successful);
  EXPECT_FALSE(parameters.set("map_frame", ParameterValue(std::string("odom"))).successful);
}

TEST(FusionComponentTest, BadParametersAreConfigurationErrors) {
  auto context = testing::make_context();
  EXPECT_FALSE(testing::configuration_errors(
                   "vantage::perception::FusionNode", context,
                   {{"fusion.initial_confidence", 0.05}, {"fusion.deletion_threshold", 0.1}})
                   .empty());
  EXPECT_FALSE(
      testing::configuration_errors("vantage::perception::FusionNode", context,
                                    {{"projection.min_depth", 3.0}, {"projection.max_depth", 2.0}})
          .empty());
  const auto file = testing::fresh_folder("not_a_folder") / "file";
  std::ofstream(file) << "x";
  const auto errors = testing::configuration_errors(
      "vantage::perception::FusionNode", context, {{"output_directory", (file / "out").string()}});
  ASSERT_FALSE(errors.empty());
  EXPECT_NE(errors.front().find("output_directory"), std::string::npos) << errors.front();
}

}  // namespace
}  // namespace vantage::perception
