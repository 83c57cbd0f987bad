#include <vantage/base/depth_camera.hpp>
#include <vantage/base/options.hpp>

namespace vantage {

const options::Schema<DepthCameraSpec>& DepthCameraSpec::schema() {
  static const options::Schema<DepthCameraSpec> s = [] {
    using D = DepthCameraSpec;
    options::Schema<D> o;
    o.add("hfov", &D::hfov,
          {.min = 0.1, .max = 170.0 * std::numbers::pi / 180.0, .max_exclusive = true}, "rad",
          "The camera's horizontal field of view")
        .add("depth_min", &D::depth_min, {0.05, 10.0}, "m",
             "Nearest depth the camera measures (along the optical axis)")
        .add("depth_max", &D::depth_max, {0.1, 20.0}, "m",
             "Farthest depth the camera measures (along the optical axis)")
        .check_with([](const D& d) -> std::optional<std::string> {
          if (d.depth_min < d.depth_max) return std::nullopt;
          return "camera.depth_min (" + std::to_string(d.depth_min) +
                 ") must be less than camera.depth_max (" + std::to_string(d.depth_max) + ")";
        });
    return o;
  }();
  return s;
}

}  // namespace vantage
