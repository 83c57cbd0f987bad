#include <vantage/grid/map_io.hpp>

#include <cmath>
#include <fstream>
#include <vector>

#include <vantage/base/yaml_reader.hpp>
#include <vantage/grid/image_io.hpp>

namespace vantage::grid {

Result<MapFile, MapIoError> load_map(const std::filesystem::path& yaml_path) {
  auto doc = load_yaml_file(yaml_path);
  if (!doc) return fail_from(MapIoError::kYaml, doc.error());
  auto top = YamlMap::from(*doc, yaml_path.string());
  if (!top) return fail_from(MapIoError::kYaml, top.error());
  YamlMap& m = *top;

  auto image = m.get<std::string>("image");
  auto resolution = m.get<double>("resolution");
  auto origin = m.get<std::vector<double>>("origin");
  auto negate = m.get_or<int>("negate", 0);
  auto occupied_thresh = m.get_or<double>("occupied_thresh", 0.65);
  auto free_thresh = m.get_or<double>("free_thresh", 0.196);
  auto mode = m.get_or<std::string>("mode", "trinary");
  for (const auto* r : {&resolution, &occupied_thresh, &free_thresh}) {
    if (!*r) return fail_from(MapIoError::kYaml, r->error());
  }
  if (!image) return fail_from(MapIoError::kYaml, image.error());
  if (!origin) return fail_from(MapIoError::kYaml, origin.error());
  if (!negate) return fail_from(MapIoError::kYaml, negate.error());
  if (!mode) return fail_from(MapIoError::kYaml, mode.error());
  if (auto done = m.finish(); !done) return fail_from(MapIoError::kYaml, done.error());

  if (!(*resolution > 0.0)) {
    return fail(MapIoError::kYaml, "{}: resolution must be positive, got {}", m.where("resolution"),
                *resolution);
  }
  if (origin->size() != 3) {
    return fail(MapIoError::kYaml, "{}: origin must be [x, y, yaw], got {} values",
                m.where("origin"), origin->size());
  }
  if (std::abs((*origin)[2]) > 1e-9) {
    return fail(MapIoError::kUnsupported, "{}: a rotated origin (yaw {}) is not supported",
                m.where("origin"), (*origin)[2]);
  }
  if (*mode != "trinary" && *mode != "scale" && *mode != "raw") {
    return fail(MapIoError::kYaml, "{}: mode must be trinary, scale or raw, got '{}'",
                m.where("mode"), *mode);
  }
  if (!(*free_thresh >= 0.0 && *free_thresh < *occupied_thresh && *occupied_thresh <= 1.0)) {
    return fail(MapIoError::kYaml, "{}: need 0 <= free_thresh < occupied_thresh <= 1",
                m.where("occupied_thresh"));
  }

  std::filesystem::path image_path = *image;
  if (image_path.is_relative()) image_path = yaml_path.parent_path() / image_path;
  auto img = read_grey_image(image_path);
  if (!img) {
    return fail(MapIoError::kImageMissing, "{}: cannot read image '{}': {}", m.where("image"),
                image_path.string(), img.error().message);
  }
  GridGeometry g;
  g.origin = {(*origin)[0], (*origin)[1]};
  g.resolution = *resolution;
  g.width = img->width;
  g.height = img->height;
  MapFile out{OccupancyGrid(g), std::filesystem::absolute(image_path)};
  for (int row = 0; row < img->height; ++row) {
    const int y = img->height - 1 - row;  // image row 0 is the top of the map
    for (int x = 0; x < img->width; ++x) {
      const int value = img->at(x, row);
      std::int8_t cell;
      if (*mode == "raw") {
        cell = value <= 100 ? static_cast<std::int8_t>(value) : kUnknown;
      } else {
        const double p = *negate ? value / 255.0 : (255.0 - value) / 255.0;
        if (p > *occupied_thresh) {
          cell = kOccupied;
        } else if (p < *free_thresh) {
          cell = kFree;
        } else if (*mode == "scale") {
          cell = static_cast<std::int8_t>(
              std::lround(99.0 * (p - *free_thresh) / (*occupied_thresh - *free_thresh)));
        } else {
          cell = kUnknown;
        }
      }
      out.grid.at({x, y}) = cell;
    }
  }
  return out;
}

Result<void, MapIoError> save_map(const OccupancyGrid& grid, const std::filesystem::path& base) {
  const GridGeometry& g = grid.geometry;
  GreyImage img(g.width, g.height);
  for (int y = 0; y < g.height; ++y) {
    const int row = g.height - 1 - y;
    for (int x = 0; x < g.width; ++x) {
      const std::int8_t v = grid.at({x, y});
      img.at(x, row) = v < 0 ? 205 : (v >= 65 ? 0 : (v <= 25 ? 254 : 205));
    }
  }
  std::filesystem::path pgm = base;
  pgm += ".pgm";
  std::filesystem::path yaml = base;
  yaml += ".yaml";
  if (auto written = write_pgm(img, pgm, PgmEncoding::kBinary,
                               fmt::format("CREATOR: vantage save_map {:.3f} m/pix", g.resolution));
      !written) {
    return fail_from(MapIoError::kWrite, written.error());
  }
  std::ofstream out(yaml);
  out << fmt::format(
      "image: {}\nmode: trinary\nresolution: {}\norigin: [{}, {}, 0.0]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
      pgm.filename().string(), g.resolution, g.origin.x(), g.origin.y());
  if (!out) return fail(MapIoError::kWrite, "{}: cannot write map metadata", yaml.string());
  return {};
}

}  // namespace vantage::grid
