#pragma once
// Scenes for the perception component tests: a room of vantage::sim with objects, panoramas
// rendered by the simulated Xtion turning in place and stitched by mapping::PanoramaBuilder
// (what PanoramaCapture publishes), with the simulator's ground truth of every camera frame
// (what SimWorld publishes on ground_truth/objects_in_view); components made by class name
// from the plugin index, as a container makes them.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include <vantage/base/pose2.hpp>
#include <vantage/base/time.hpp>
#include <vantage/context.hpp>
#include <vantage/mapping/panorama.hpp>
#include <vantage/node.hpp>
#include <vantage/sim/world.hpp>

#include <vantage_msgs/msg/objects_in_view.hpp>
#include <vantage_msgs/msg/panorama.hpp>

namespace vantage::perception::testing {

using Parameters = std::vector<std::pair<std::string, ParameterValue>>;

/// Everything in this process: no DDS.
std::shared_ptr<Context> make_context();
/// A node on simulated time, without parameter services.
NodeOptions node_options(const std::shared_ptr<Context>& context,
                         const Parameters& parameters = {});
/// A component built by class name; nullptr (and a test failure) when its configuration is
/// rejected or a parameter is unknown.
std::unique_ptr<Node> make_component(const std::string& class_name,
                                     const std::shared_ptr<Context>& context,
                                     const Parameters& parameters);
/// The configuration errors a component reports for `parameters` (the component is dropped).
std::vector<std::string> configuration_errors(const std::string& class_name,
                                              const std::shared_ptr<Context>& context,
                                              const Parameters& parameters);
/// An empty folder under the temporary directory.
std::filesystem::path fresh_folder(const std::string& name);

/// An upright box object facing `facing` (its front side's normal points there).
sim::SimObject box_object(std::string name, std::string object_class, Eigen::Vector2d centre,
                          Eigen::Vector2d facing, double size_x, double size_y, double height,
                          sim::Rgb colour);

/// A walled room of size_x x size_y metres (walls one 5 cm cell thick on the border).
sim::World room(double size_x, double size_y, std::vector<sim::SimObject> objects);

struct RenderedPanorama {
  mapping::Panorama panorama;
  vantage_msgs::msg::Panorama message;
  /// Ground truth of each camera frame of the turn, stamps inside the capture window.
  std::vector<vantage_msgs::msg::ObjectsInView> ground_truth;
};

/// The panorama of a turn in place of the robot at `base` (world = map frame): camera frames
/// every 5 degrees over 360 + 58 degrees from base.yaw, 0.1 s apart from `start`, stitched
/// with `columns` columns; the panorama frame is the base pose lifted to camera height.
RenderedPanorama render_panorama(const sim::World& world, const Pose2& base, Time start,
                                 std::uint64_t capture_id, int columns = 1440);

/// Independent oracle: the panorama columns (box coordinates, [first, last)) covered by an
/// upright box object, from the azimuths of its footprint corners seen from the panorama
/// centre (an upright prism's azimuth extent is that of its footprint).
std::pair<double, double> object_columns(const sim::SimObject& object,
                                         const Eigen::Isometry3d& map_from_panorama,
                                         const mapping::CylindricalProjection& projection);

}  // namespace vantage::perception::testing
