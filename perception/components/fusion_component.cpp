// vantage::perception::FusionNode: fuses the detections of every panorama into the 3D label map
// (object-discovery seed, Section 3.3) and publishes the objects and the label uncertainty.
//
//   subscribes  panorama            vantage_msgs/Panorama (reliable)
//               detections          vision_msgs/Detection2DArray (reliable); matched to its
//                                   panorama by header stamp, in either arrival order
//               angle_grid/flat     nav_msgs/OccupancyGrid (reliable, transient local): the
//                                   planner's grid, whose geometry the uncertainty map takes
//   publishes   objects             vision_msgs/Detection3DArray (latched): one per fused object,
//                                   map frame, results = {class, confidence}, id = object id
//               objects/fused       vantage_msgs/FusedObjects (latched): the same objects with
//                                   the panoramas (capture ids) that support each, detections,
//                                   voxels and class fraction
//               label_uncertainty   nav_msgs/OccupancyGrid (latched): 0..100 = label uncertainty
//                                   in percent, 100 where the camera never looked
//   writes      <output_directory>/objects.json after every panorama ("" = no file)
//
// Each panorama is one view (view id = capture_id): its depth marks the space it saw, each of
// its detections is projected with the panorama's depth (cylinder distance) into the map frame
// and fused. The panorama's pose must be in map_frame. Until a grid arrives on angle_grid/flat
// the uncertainty map covers what the label map holds, grown by uncertainty.margin.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include <vantage/component.hpp>
#include <vantage/convert/detection.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/convert/panorama.hpp>
#include <vantage/perception/label_map.hpp>
#include <vantage/perception/label_uncertainty.hpp>
#include <vantage/perception/objects.hpp>
#include <vantage/perception/panorama_detection.hpp>
#include <vantage/perception/projection.hpp>

#include "declare.hpp"
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <vantage_msgs/msg/fused_objects.hpp>
#include <vantage_msgs/msg/panorama.hpp>
#include <vision_msgs/msg/detection2_d_array.hpp>
#include <vision_msgs/msg/detection3_d_array.hpp>

namespace vantage::perception {
namespace {

using detail::declare_double;
using detail::declare_int;
using detail::declare_plain;

FusionOptions declare_fusion(Node& n) {
  FusionOptions o;
  const std::string p = "fusion.";
  o.voxel_size = declare_double(n, p + "voxel_size", o.voxel_size, 0.005, 1.0, "Voxel edge, m");
  o.new_label_max_labelled =
      declare_double(n, p + "new_label_max_labelled", o.new_label_max_labelled, 0.0, 1.0,
                     "Labelled fraction of a proposal below which it gets a new label (seed: 5%)");
  o.initial_confidence = declare_double(n, p + "initial_confidence", o.initial_confidence, 0.0, 1.0,
                                        "Confidence of a newly given label");
  o.confidence_increment = declare_double(n, p + "confidence_increment", o.confidence_increment,
                                          0.0, 1.0, "Gain of a voxel's absorbing label");
  o.confidence_decrement = declare_double(n, p + "confidence_decrement", o.confidence_decrement,
                                          0.0, 1.0, "Loss of the other labels in those voxels");
  o.deletion_threshold = declare_double(n, p + "deletion_threshold", o.deletion_threshold, 0.0, 1.0,
                                        "A voxel's label below this confidence is deleted");
  o.max_confidence =
      declare_double(n, p + "max_confidence", o.max_confidence, 0.0, 1.0, "Confidence ceiling");
  o.min_proposal_voxels = declare_int(n, p + "min_proposal_voxels", o.min_proposal_voxels, 1,
                                      1000000, "Proposals with fewer voxels are ignored");
  o.observed_min_z = declare_double(n, p + "observed_min_z", o.observed_min_z, -10.0, 10.0,
                                    "Lowest depth point (m) that marks its column seen");
  o.observed_max_z = declare_double(n, p + "observed_max_z", o.observed_max_z, -10.0, 10.0,
                                    "Highest depth point (m) that marks its column seen");
  return o;
}

ProjectionOptions declare_projection(Node& n) {
  ProjectionOptions o;
  const std::string p = "projection.";
  o.min_depth = declare_double(n, p + "min_depth", o.min_depth, 0.0, 100.0,
                               "Metres; nearer depth values are ignored");
  o.max_depth = declare_double(n, p + "max_depth", o.max_depth, 0.0, 100.0,
                               "Metres; farther depth values are ignored");
  o.pixel_stride = declare_int(n, p + "pixel_stride", o.pixel_stride, 1, 64,
                               "Every n-th pixel of a detection is projected");
  o.box_depth_band = declare_double(n, p + "box_depth_band", o.box_depth_band, 0.001, 10.0,
                                    "Metres around a box's median depth that belong to it");
  o.min_height = declare_double(n, p + "min_height", o.min_height, -10.0, 10.0,
                                "Metres above the floor; lower proposal points are dropped");
  o.observe_stride = declare_int(n, p + "observe_stride", o.observe_stride, 1, 64,
                                 "Pixel stride of the depth points that mark space as seen");
  return o;
}

ObjectOptions declare_objects(Node& n) {
  ObjectOptions o;
  const std::string p = "objects.";
  o.min_voxels =
      declare_int(n, p + "min_voxels", o.min_voxels, 1, 100000000, "Smaller objects are omitted");
  o.min_views = declare_int(n, p + "min_views", o.min_views, 1, 100000,
                            "Objects seen in fewer panoramas are omitted");
  o.min_confidence = declare_double(n, p + "min_confidence", o.min_confidence, 0.0, 1.0,
                                    "Objects of lower mean confidence are omitted");
  o.merge_distance = declare_double(n, p + "merge_distance", o.merge_distance, 0.0, 2.0,
                                    "Metres between voxels of one class that join one object");
  return o;
}

}  // namespace

class FusionNode : public Node {
 public:
  explicit FusionNode(const NodeOptions& options) : Node("fusion", options) {
    std::vector<std::string> errors;
    map_frame_ = declare_plain<std::string>(*this, "map_frame", "map",
                                            "Frame of the panoramas' poses and of the outputs");
    output_directory_ = declare_plain<std::string>(*this, "output_directory", "",
                                                   "Folder of objects.json (\"\" = no file)");
    const FusionOptions fusion = declare_fusion(*this);
    projection_ = declare_projection(*this);
    objects_ = declare_objects(*this);
    resolution_ = declare_double(*this, "uncertainty.resolution", 0.05, 0.005, 10.0,
                                 "Cell size (m) of the uncertainty map before a grid arrives");
    margin_ = declare_double(*this, "uncertainty.margin", 1.0, 0.0, 100.0,
                             "Metres around the label map of that uncertainty map");
    max_pending_ = static_cast<std::size_t>(
        declare_int(*this, "max_pending", 4, 1, 100,
                    "Panoramas (and detection messages) kept while waiting for their match"));

    if (map_frame_.empty()) errors.push_back("map_frame must not be empty");
    if (auto ok = projection_.validate(); !ok) errors.push_back(ok.error().message);
    if (auto ok = objects_.validate(); !ok) errors.push_back(ok.error().message);
    auto map = LabelMap::create(fusion);
    if (!map) errors.push_back(map.error().message);
    if (!output_directory_.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(output_directory_, ec);
      if (ec) {
        errors.push_back(fmt::format("output_directory '{}' cannot be created: {}",
                                     output_directory_, ec.message()));
      }
    }
    if (!errors.empty()) {
      for (std::string& e : errors) report_configuration_error(std::move(e));
      return;
    }
    map_.emplace(std::move(*map));

    objects_publisher_ =
        create_publisher<vision_msgs::msg::Detection3DArray>("objects", QoS::latched());
    fused_publisher_ =
        create_publisher<vantage_msgs::msg::FusedObjects>("objects/fused", QoS::latched());
    uncertainty_publisher_ =
        create_publisher<nav_msgs::msg::OccupancyGrid>("label_uncertainty", QoS::latched());
    panorama_subscription_ = create_subscription<vantage_msgs::msg::Panorama>(
        "panorama", QoS::default_qos(),
        [this](std::shared_ptr<const vantage_msgs::msg::Panorama> m) {
          on_panorama(std::move(m));
        });
    detections_subscription_ = create_subscription<vision_msgs::msg::Detection2DArray>(
        "detections", QoS::default_qos(),
        [this](std::shared_ptr<const vision_msgs::msg::Detection2DArray> m) {
          on_detections(std::move(m));
        });
    grid_subscription_ = create_subscription<nav_msgs::msg::OccupancyGrid>(
        "angle_grid/flat", QoS::latched(),
        [this](const nav_msgs::msg::OccupancyGrid& m) { on_grid(m); });
  }

 private:
  template <typename M>
  void remember(std::map<std::int64_t, std::shared_ptr<const M>>& pending, std::int64_t stamp,
                std::shared_ptr<const M> message, const char* what) {
    pending[stamp] = std::move(message);
    while (pending.size() > max_pending_) {
      logger().warn("dropping the {} of {} s: no match arrived", what,
                    Time(pending.begin()->first).to_string());
      pending.erase(pending.begin());
    }
  }

  void on_panorama(std::shared_ptr<const vantage_msgs::msg::Panorama> msg) {
    const std::int64_t stamp = convert::from_msg(msg->header().stamp()).nanoseconds();
    if (auto it = detections_.find(stamp); it != detections_.end()) {
      const auto detections = std::move(it->second);
      detections_.erase(it);
      integrate(*msg, *detections);
      return;
    }
    remember(panoramas_, stamp, std::move(msg), "panorama");
  }

  void on_detections(std::shared_ptr<const vision_msgs::msg::Detection2DArray> msg) {
    const std::int64_t stamp = convert::from_msg(msg->header().stamp()).nanoseconds();
    if (auto it = panoramas_.find(stamp); it != panoramas_.end()) {
      const auto panorama = std::move(it->second);
      panoramas_.erase(it);
      integrate(*panorama, *msg);
      return;
    }
    remember(detections_, stamp, std::move(msg), "detections");
  }

  void on_grid(const nav_msgs::msg::OccupancyGrid& msg) {
    auto grid = convert::from_message(msg);
    if (!grid) {
      logger().warn("grid on {} unusable: {}", grid_subscription_->topic(), grid.error().message);
      return;
    }
    if (grid_geometry_ && *grid_geometry_ == grid->geometry) return;
    grid_geometry_ = grid->geometry;
    if (!map_->observed_columns().empty()) publish_uncertainty();
  }

  void integrate(const vantage_msgs::msg::Panorama& panorama_msg,
                 const vision_msgs::msg::Detection2DArray& detections_msg) {
    const std::uint64_t capture = panorama_msg.capture_id();
    auto panorama = convert::from_message(panorama_msg);
    if (!panorama) {
      logger().warn("panorama {} unusable: {}", capture, panorama.error().message);
      return;
    }
    if (panorama->frame_id != map_frame_) {
      logger().warn("panorama {} is in frame '{}', not '{}': skipped", capture, panorama->frame_id,
                    map_frame_);
      return;
    }
    const std::vector<Detection> detections = convert::from_message(detections_msg);
    auto results =
        integrate_view(*map_, static_cast<std::int64_t>(capture), detections, panorama->depth,
                       cylindrical_unprojector(panorama->projection), panorama->pose, projection_);
    if (!results) {
      logger().error("panorama {}: fusion failed: {}", capture, results.error().message);
      return;
    }
    int created = 0, absorbed = 0, rejected = 0;
    for (const IntegrationResult& r : *results) {
      if (r.rule == FusionRule::kNewLabel) ++created;
      if (r.rule == FusionRule::kAbsorbed) ++absorbed;
      if (r.rule == FusionRule::kRejected) ++rejected;
    }
    const std::vector<FusedObject> objects = extract_objects(*map_, objects_);
    const Time stamp = now();
    objects_publisher_->publish(convert::to_detection3d_message(objects, stamp, map_frame_));
    fused_publisher_->publish(convert::to_fused_objects_message(objects, stamp, map_frame_));
    publish_uncertainty();
    if (!output_directory_.empty()) {
      const std::filesystem::path path = std::filesystem::path(output_directory_) / "objects.json";
      if (auto ok = write_objects_json(path, objects); !ok) {
        logger().error("{}", ok.error().message);
      }
    }
    logger().info(
        "panorama {}: {} detections -> {} new labels, {} absorbed, {} too small; {} objects",
        capture, detections.size(), created, absorbed, rejected, objects.size());
  }

  void publish_uncertainty() {
    const grid::GridGeometry geometry =
        grid_geometry_ ? *grid_geometry_ : label_map_bounds(*map_, resolution_, margin_);
    if (geometry.width <= 0 || geometry.height <= 0) return;
    const grid::OccupancyGrid percent = uncertainty_to_grid(label_uncertainty_map(*map_, geometry));
    uncertainty_publisher_->publish(convert::to_message(percent, now(), map_frame_));
  }

  std::string map_frame_;
  std::string output_directory_;
  ProjectionOptions projection_;
  ObjectOptions objects_;
  double resolution_ = 0.05;
  double margin_ = 1.0;
  std::size_t max_pending_ = 4;
  std::optional<LabelMap> map_;
  std::optional<grid::GridGeometry> grid_geometry_;
  std::map<std::int64_t, std::shared_ptr<const vantage_msgs::msg::Panorama>> panoramas_;
  std::map<std::int64_t, std::shared_ptr<const vision_msgs::msg::Detection2DArray>> detections_;
  std::shared_ptr<Publisher<vision_msgs::msg::Detection3DArray>> objects_publisher_;
  std::shared_ptr<Publisher<vantage_msgs::msg::FusedObjects>> fused_publisher_;
  std::shared_ptr<Publisher<nav_msgs::msg::OccupancyGrid>> uncertainty_publisher_;
  std::shared_ptr<Subscription<vantage_msgs::msg::Panorama>> panorama_subscription_;
  std::shared_ptr<Subscription<vision_msgs::msg::Detection2DArray>> detections_subscription_;
  std::shared_ptr<Subscription<nav_msgs::msg::OccupancyGrid>> grid_subscription_;
};

}  // namespace vantage::perception

VANTAGE_REGISTER_COMPONENT(vantage::perception::FusionNode)
