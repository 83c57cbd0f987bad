// World folders: world.yaml (optional), the map_server map, objects.yaml (optional).

#include <cmath>
#include <map>
#include <numbers>

#include <vantage/base/yaml_reader.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/sim/world.hpp>

#include "world_checks.hpp"

namespace vantage::sim {
namespace {

namespace fs = std::filesystem;

template <typename T>
SimResult<T> yaml_ok(ConfigResult<T> r) {
  if (!r) return fail_from(SimError::kYaml, r.error());
  return std::move(*r);
}

SimResult<Pose2> read_pose(YamlMap& m, std::string_view key) {
  auto v = yaml_ok(m.get<std::vector<double>>(key));
  if (!v) return std::unexpected(v.error());
  if (v->size() != 3) {
    return fail(SimError::kYaml, "{}: must be [x, y, yaw] (metres, radians), got {} values",
                m.where(key), v->size());
  }
  return Pose2{(*v)[0], (*v)[1], normalize_angle((*v)[2])};
}

SimResult<Pose2> pose_from_node(const YAML::Node& node, const std::string& file,
                                const std::string& what) {
  auto v = yaml_convert<std::vector<double>>(node);
  if (!v || v->size() != 3) {
    return fail(SimError::kYaml, "{}: {} must be [x, y, yaw] (metres, radians)",
                yaml_location(file, node), what);
  }
  return Pose2{(*v)[0], (*v)[1], normalize_angle((*v)[2])};
}

SimResult<Rgb> read_colour(YamlMap& m, std::string_view key, Rgb fallback) {
  if (!m.has(key)) return fallback;
  auto v = yaml_ok(m.get<std::vector<int>>(key));
  if (!v) return std::unexpected(v.error());
  if (v->size() != 3 || std::any_of(v->begin(), v->end(), [](int c) { return c < 0 || c > 255; })) {
    return fail(SimError::kYaml, "{}: must be [r, g, b] with values 0-255", m.where(key));
  }
  return Rgb{static_cast<std::uint8_t>((*v)[0]), static_cast<std::uint8_t>((*v)[1]),
             static_cast<std::uint8_t>((*v)[2])};
}

SimResult<Texture> read_texture(YamlMap& m) {
  auto name = yaml_ok(m.get_or<std::string>("texture", "plain"));
  if (!name) return std::unexpected(name.error());
  static const std::map<std::string, Texture, std::less<>> kNames = {{"plain", Texture::kPlain},
                                                                     {"stripes", Texture::kStripes},
                                                                     {"checker", Texture::kChecker},
                                                                     {"dots", Texture::kDots},
                                                                     {"noise", Texture::kNoise}};
  const auto it = kNames.find(*name);
  if (it == kNames.end()) {
    return fail(SimError::kYaml,
                "{}: texture must be plain, stripes, checker, dots or noise, got '{}'",
                m.where("texture"), *name);
  }
  return it->second;
}

SimResult<std::uint8_t> read_sides(YamlMap& m) {
  if (!m.has("sides")) return side::kAll;
  auto node = yaml_ok(m.node("sides"));
  if (!node) return std::unexpected(node.error());
  static const std::map<std::string, std::uint8_t, std::less<>> kNames = {
      {"front", side::kFront}, {"back", side::kBack}, {"left", side::kLeft},
      {"right", side::kRight}, {"all", side::kAll},   {"none", side::kNone}};
  std::vector<std::string> names;
  if (node->IsScalar()) {
    names.push_back(node->Scalar());
  } else if (auto list = yaml_convert<std::vector<std::string>>(*node)) {
    names = *list;
  } else {
    return fail(SimError::kYaml, "{}: sides must be all, none or a list of front/back/left/right",
                m.where("sides"));
  }
  std::uint8_t bits = 0;
  for (const std::string& n : names) {
    const auto it = kNames.find(n);
    if (it == kNames.end()) {
      return fail(SimError::kYaml, "{}: unknown side '{}' (front, back, left, right, all, none)",
                  m.where("sides"), n);
    }
    bits |= it->second;
  }
  return bits;
}

struct ObjectEntry {
  SimObject object;
  bool has_pose = false;
  std::string where;  // file:line of the entry
};

SimResult<ObjectEntry> read_object(const YAML::Node& node, const std::string& file, int index) {
  auto mr = YamlMap::from(node, file, fmt::format("objects[{}]", index));
  if (!mr) return fail_from(SimError::kYaml, mr.error());
  YamlMap& m = *mr;
  ObjectEntry e;
  e.where = yaml_location(file, node);
  SimObject& o = e.object;
  auto name = yaml_ok(m.get<std::string>("name"));
  if (!name) return std::unexpected(name.error());
  o.name = *name;
  auto cls = yaml_ok(m.get_or<std::string>("class", ""));
  if (!cls) return std::unexpected(cls.error());
  o.object_class = *cls;
  const bool box = m.has("box"), cylinder = m.has("cylinder");
  if (box == cylinder) {
    return fail(SimError::kYaml,
                "{}: object '{}' needs exactly one of box: [size_x, size_y] or "
                "cylinder: radius",
                e.where, o.name);
  }
  if (box) {
    auto size = yaml_ok(m.get<std::vector<double>>("box"));
    if (!size) return std::unexpected(size.error());
    if (size->size() != 2) {
      return fail(SimError::kYaml, "{}: box must be [size_x, size_y] (metres)", m.where("box"));
    }
    o.shape = Shape::kBox;
    o.size_x = (*size)[0];
    o.size_y = (*size)[1];
  } else {
    auto r = yaml_ok(m.get<double>("cylinder"));
    if (!r) return std::unexpected(r.error());
    o.shape = Shape::kCylinder;
    o.radius = *r;
    o.size_x = o.size_y = 2.0 * *r;
  }
  auto height = yaml_ok(m.get<double>("height"));
  if (!height) return std::unexpected(height.error());
  o.height = *height;
  auto z = yaml_ok(m.get_or<double>("z", 0.0));
  if (!z) return std::unexpected(z.error());
  o.z = *z;
  auto colour = read_colour(m, "colour", o.colour);
  if (!colour) return std::unexpected(colour.error());
  o.colour = *colour;
  auto texture = read_texture(m);
  if (!texture) return std::unexpected(texture.error());
  o.texture = *texture;
  auto sides = read_sides(m);
  if (!sides) return std::unexpected(sides.error());
  o.sides = *sides;
  if (m.has("pose")) {
    auto pose = read_pose(m, "pose");
    if (!pose) return std::unexpected(pose.error());
    o.pose = *pose;
    e.has_pose = true;
  }
  if (auto done = m.finish(); !done) return fail_from(SimError::kYaml, done.error());
  if (auto problem = detail::check_object(o, grid::GridGeometry{{0, 0}, 1.0, 0, 0});
      problem && problem->first != SimError::kObjectOutsideMap) {
    return fail(problem->first, "{}: {}", e.where, problem->second);
  }
  return e;
}

struct ObjectsFile {
  std::vector<SimObject> objects;
  std::optional<Pose2> start;
  int placement_count = 1;
};

SimResult<ObjectsFile> read_objects(const fs::path& path, int placement,
                                    const grid::GridGeometry& geometry) {
  const std::string file = path.string();
  auto doc = load_yaml_file(path);
  if (!doc) return fail_from(SimError::kYaml, doc.error());
  auto top = YamlMap::from(*doc, file);
  if (!top) return fail_from(SimError::kYaml, top.error());
  ObjectsFile out;
  std::vector<ObjectEntry> entries;
  if (top->has("objects")) {
    auto list = yaml_ok(top->node("objects"));
    if (!list) return std::unexpected(list.error());
    if (!list->IsSequence()) {
      return fail(SimError::kYaml, "{}: objects must be a list", top->where("objects"));
    }
    int index = 0;
    for (const YAML::Node& item : *list) {
      auto e = read_object(item, file, index++);
      if (!e) return std::unexpected(e.error());
      entries.push_back(std::move(*e));
    }
  }
  std::vector<YAML::Node> placements;
  if (top->has("placements")) {
    auto list = yaml_ok(top->node("placements"));
    if (!list) return std::unexpected(list.error());
    if (!list->IsSequence() || list->size() == 0) {
      return fail(SimError::kYaml, "{}: placements must be a non-empty list",
                  top->where("placements"));
    }
    for (const YAML::Node& p : *list) placements.push_back(p);
  }
  if (auto done = top->finish(); !done) return fail_from(SimError::kYaml, done.error());
  out.placement_count = placements.empty() ? 1 : static_cast<int>(placements.size());
  if (placement < 1 || placement > out.placement_count) {
    return fail(SimError::kPlacement, "{}: placement {} does not exist (the world has {})", file,
                placement, out.placement_count);
  }
  if (!placements.empty()) {
    const YAML::Node& node = placements[static_cast<std::size_t>(placement - 1)];
    auto pr = YamlMap::from(node, file, fmt::format("placements[{}]", placement - 1));
    if (!pr) return fail_from(SimError::kYaml, pr.error());
    YamlMap& p = *pr;
    if (p.has("start")) {
      auto start = read_pose(p, "start");
      if (!start) return std::unexpected(start.error());
      out.start = *start;
    }
    if (p.has("poses")) {
      auto poses = yaml_ok(p.node("poses"));
      if (!poses) return std::unexpected(poses.error());
      if (!poses->IsMap()) {
        return fail(SimError::kYaml, "{}: poses must map object names to [x, y, yaw]",
                    p.where("poses"));
      }
      for (const auto& kv : *poses) {
        const std::string name = kv.first.as<std::string>();
        auto it = std::find_if(entries.begin(), entries.end(),
                               [&](const ObjectEntry& e) { return e.object.name == name; });
        if (it == entries.end()) {
          return fail(SimError::kPlacement, "{}: placement {} poses an unknown object '{}'",
                      yaml_location(file, kv.first), placement, name);
        }
        auto pose = pose_from_node(kv.second, file, fmt::format("the pose of '{}'", name));
        if (!pose) return std::unexpected(pose.error());
        it->object.pose = *pose;
        it->has_pose = true;
      }
    }
    if (auto done = p.finish(); !done) return fail_from(SimError::kYaml, done.error());
  }
  for (ObjectEntry& e : entries) {
    if (!e.has_pose) {
      return fail(SimError::kPlacement,
                  "{}: object '{}' has no pose (neither `pose` nor one in placement {})", e.where,
                  e.object.name, placement);
    }
    if (auto problem = detail::check_object(e.object, geometry)) {
      return fail(problem->first, "{}: {}", e.where, problem->second);
    }
    out.objects.push_back(std::move(e.object));
  }
  return out;
}

}  // namespace

SimResult<World> World::load(const std::filesystem::path& folder, int placement) {
  if (!fs::is_directory(folder)) {
    return fail(SimError::kWorldFolder, "{}: world folder not found", folder.string());
  }
  WorldProperties props;
  props.name = fs::absolute(folder).lexically_normal().filename().string();
  if (props.name.empty()) props.name = fs::absolute(folder).parent_path().filename().string();
  fs::path map_path = folder / "map.yaml";
  fs::path objects_path = folder / "objects.yaml";
  bool objects_required = false;
  std::optional<Pose2> start;
  const fs::path world_path = folder / "world.yaml";
  if (fs::exists(world_path)) {
    const std::string file = world_path.string();
    auto doc = load_yaml_file(world_path);
    if (!doc) return fail_from(SimError::kYaml, doc.error());
    auto mr = YamlMap::from(*doc, file);
    if (!mr) return fail_from(SimError::kYaml, mr.error());
    YamlMap& m = *mr;
    auto name = yaml_ok(m.get_or<std::string>("name", props.name));
    if (!name) return std::unexpected(name.error());
    props.name = *name;
    auto map_name = yaml_ok(m.get_or<std::string>("map", "map.yaml"));
    if (!map_name) return std::unexpected(map_name.error());
    map_path = folder / *map_name;
    auto wall_height = yaml_ok(m.get_or<double>("wall_height", props.wall_height));
    if (!wall_height) return std::unexpected(wall_height.error());
    if (auto r = check_range(m, "wall_height", *wall_height, 0.5, 20.0); !r) {
      return fail_from(SimError::kYaml, r.error());
    }
    props.wall_height = *wall_height;
    auto carve = yaml_ok(m.get_or<double>("carve_objects", -1.0));
    if (!carve) return std::unexpected(carve.error());
    if (m.has("carve_objects")) {
      if (auto r = check_range(m, "carve_objects", *carve, 0.0, 1.0); !r) {
        return fail_from(SimError::kYaml, r.error());
      }
    }
    props.carve_objects = *carve;
    if (m.has("start")) {
      auto s = read_pose(m, "start");
      if (!s) return std::unexpected(s.error());
      start = *s;
    }
    if (m.has("objects")) {
      auto o = yaml_ok(m.get<std::string>("objects"));
      if (!o) return std::unexpected(o.error());
      objects_path = folder / *o;
      objects_required = true;
    }
    if (m.has("appearance")) {
      auto ar = yaml_ok(m.map("appearance"));
      if (!ar) return std::unexpected(ar.error());
      auto wall = read_colour(*ar, "wall_colour", props.appearance.wall);
      if (!wall) return std::unexpected(wall.error());
      auto floor = read_colour(*ar, "floor_colour", props.appearance.floor);
      if (!floor) return std::unexpected(floor.error());
      auto ceiling = read_colour(*ar, "ceiling_colour", props.appearance.ceiling);
      if (!ceiling) return std::unexpected(ceiling.error());
      props.appearance = {*wall, *floor, *ceiling};
      if (auto done = ar->finish(); !done) return fail_from(SimError::kYaml, done.error());
    }
    if (auto done = m.finish(); !done) return fail_from(SimError::kYaml, done.error());
  }
  if (!fs::exists(map_path)) {
    return fail(SimError::kWorldFolder, "{}: map file not found", map_path.string());
  }
  auto map = grid::load_map(map_path);
  if (!map) return fail_from(SimError::kMap, map.error());

  ObjectsFile objects;
  if (fs::exists(objects_path)) {
    auto read = read_objects(objects_path, placement, map->grid.geometry);
    if (!read) return std::unexpected(read.error());
    objects = std::move(*read);
  } else if (objects_required) {
    return fail(SimError::kWorldFolder, "{}: objects file not found", objects_path.string());
  } else if (placement != 1) {
    return fail(SimError::kPlacement, "{}: placement {} does not exist (the world has 1)",
                folder.string(), placement);
  }
  if (objects.start) start = objects.start;
  auto world =
      World::create(std::move(map->grid), std::move(props), std::move(objects.objects), start);
  if (!world) return world;
  world->placement_ = placement;
  world->placement_count_ = objects.placement_count;
  world->map_file_ = fs::absolute(map_path);
  return world;
}

}  // namespace vantage::sim
