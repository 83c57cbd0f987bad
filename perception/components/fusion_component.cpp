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
//
// Parameters: map_frame, output_directory and fusion.* (the label map) are fixed when the node
// starts; projection.*, objects.*, uncertainty.* and max_pending may be set at run time and
// apply from the next message.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/perception/convert/detection.hpp>
#include <vantage/perception/label_map.hpp>
#include <vantage/perception/label_uncertainty.hpp>
#include <vantage/perception/objects.hpp>
#include <vantage/perception/panorama_detection.hpp>
#include <vantage/perception/projection.hpp>

#include <nav_msgs/msg/occupancy_grid.hpp>
#include <vantage_msgs/msg/fused_objects.hpp>
#include <vantage_msgs/msg/panorama.hpp>
#include <vision_msgs/msg/detection2_d_array.hpp>
#include <vision_msgs/msg/detection3_d_array.hpp>

namespace vantage::perception {
namespace {

// What the fusion fixes when it starts: frames, files and the label map.
struct Options {
  std::string map_frame = "map";
  std::string output_directory;
  FusionOptions fusion;

  FusionResult<void> validate() const {
    if (map_frame.empty()) return fail(FusionError::kInvalidOptions, "map_frame must not be empty");
    return {};
  }

  static const options::Schema<Options>& schema() {
    static const options::Schema<Options> s = [] {
      options::Schema<Options> o;
      o.add("map_frame", &Options::map_frame, "Frame of the panoramas' poses and of the outputs")
          .add("output_directory", &Options::output_directory,
               "Folder of objects.json (\"\" = no file)")
          .nest("fusion", &Options::fusion, FusionOptions::schema());
      return o;
    }();
    return s;
  }
};

// What the fusion reads at every panorama (settable at run time).
struct LiveOptions {
  ProjectionOptions projection;
  ObjectOptions objects;
  double uncertainty_resolution = 0.05;  ///< metres
  double uncertainty_margin = 1.0;       ///< metres
  int max_pending = 4;

  static const options::Schema<LiveOptions>& schema() {
    static const options::Schema<LiveOptions> s = [] {
      options::Schema<LiveOptions> o;
      o.nest("projection", &LiveOptions::projection, ProjectionOptions::schema())
          .nest("objects", &LiveOptions::objects, ObjectOptions::schema())
          .add("uncertainty.resolution", &LiveOptions::uncertainty_resolution, {0.005, 10.0}, "m",
               "Cell size of the uncertainty map before a grid arrives")
          .add("uncertainty.margin", &LiveOptions::uncertainty_margin, {0.0, 100.0}, "m",
               "Margin around the label map of that uncertainty map")
          .add("max_pending", &LiveOptions::max_pending, {1, 100}, "",
               "Panoramas (and detection messages) kept while waiting for their match");
      return o;
    }();
    return s;
  }
};

}  // namespace

class FusionNode : public Node {
 public:
  explicit FusionNode(const NodeOptions& options) : Node("fusion", options) {
    const auto bound = vantage::bind(*this, "", Options::schema());
    live_ =
        vantage::bind(*this, "", LiveOptions::schema(), LiveOptions{}, [this](const LiveOptions&) {
          logger().info("options changed: used from the next message");
        });
    if (!bound || !live_) return;
    const Options o = bound->get();
    map_frame_ = o.map_frame;
    output_directory_ = o.output_directory;
    std::vector<std::string> errors;
    auto map = LabelMap::create(o.fusion);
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
    const auto max_pending = static_cast<std::size_t>(live_->get().max_pending);
    while (pending.size() > max_pending) {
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
    const LiveOptions live = live_->get();
    auto results = integrate_view(*map_, static_cast<std::int64_t>(capture), detections,
                                  panorama->depth, cylindrical_unprojector(panorama->projection),
                                  panorama->pose, live.projection);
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
    const std::vector<FusedObject> objects = extract_objects(*map_, live.objects);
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
    const LiveOptions live = live_->get();
    const grid::GridGeometry geometry =
        grid_geometry_
            ? *grid_geometry_
            : label_map_bounds(*map_, live.uncertainty_resolution, live.uncertainty_margin);
    if (geometry.width <= 0 || geometry.height <= 0) return;
    const grid::OccupancyGrid percent = uncertainty_to_grid(label_uncertainty_map(*map_, geometry));
    uncertainty_publisher_->publish(convert::to_message(percent, now(), map_frame_));
  }

  std::string map_frame_;
  std::string output_directory_;
  std::optional<BoundOptions<LiveOptions>> live_;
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
