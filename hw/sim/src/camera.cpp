#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>

#include <vantage/base/options.hpp>
#include <vantage/sim/camera.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "noise.hpp"
#include "textures.hpp"

namespace vantage::sim {
namespace {

constexpr float kInfF = std::numeric_limits<float>::infinity();
constexpr double kNear = 1e-3;  // metres: surfaces closer than this are not drawn

enum class Kind : std::uint8_t { kCeiling, kFloor, kWall, kSide, kTop, kBottom };

// One surface a column of pixels can see.
struct Surface {
  Kind kind = Kind::kWall;
  int object = -1;
  float depth = 0;                           // vertical faces: depth along the optical axis, metres
  alignas(16) float rgb[4] = {0, 0, 0, 0};   // lit base colour (R, G, B, unused)
  alignas(16) float diff[4] = {0, 0, 0, 0};  // lit contrast colour minus rgb (textured faces)
  const TextureTile* pattern = nullptr;
  float along = 0;    // vertical faces: metres along the face
  float base_z = 0;   // vertical faces: elevation where the texture starts
  float plane_z = 0;  // horizontal faces: their elevation
};

struct ColumnObject {
  int object;
  FootprintHit hit;
};

struct PixelBox {
  int count = 0;
  int umin = std::numeric_limits<int>::max(), umax = -1;
  int vmin = std::numeric_limits<int>::max(), vmax = -1;
  void add_run(int u, int v0, int v1) {
    count += v1 - v0 + 1;
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    vmin = std::min(vmin, v0);
    vmax = std::max(vmax, v1);
  }
};

// Writes (base + w * diff) * f + n, saturated to 0..255, into px[0..2] (R, G, B); px[3] may be
// overwritten. base and diff point at 4 floats.
inline void store_rgb(std::uint8_t* px, const float* base, const float* diff, float w, float f,
                      float n) {
#if defined(__SSE2__)
  const __m128 c = _mm_add_ps(_mm_loadu_ps(base), _mm_mul_ps(_mm_loadu_ps(diff), _mm_set1_ps(w)));
  const __m128 v = _mm_add_ps(_mm_mul_ps(c, _mm_set1_ps(f)), _mm_set1_ps(n));
  const __m128i words = _mm_packs_epi32(_mm_cvttps_epi32(v), _mm_setzero_si128());
  const std::uint32_t bytes =
      static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_packus_epi16(words, words)));
  std::memcpy(px, &bytes, 4);
#else
  for (int k = 0; k < 3; ++k) {
    int i = static_cast<int>((base[k] + w * diff[k]) * f + n);
    i &= ~(i >> 31);  // negative: 0
    px[k] = static_cast<std::uint8_t>(i < 255 ? i : 255);
  }
#endif
}

// The first row from `v` on (up to n) whose surface id is not `id`, eight rows a step.
inline int run_end(const std::uint8_t* ids, int v, int n, std::uint8_t id) {
  if constexpr (std::endian::native == std::endian::little) {
    const std::uint64_t pattern = 0x0101010101010101ull * id;
    for (; v + 8 <= n; v += 8) {
      std::uint64_t word;
      std::memcpy(&word, ids + v, sizeof word);
      if (const std::uint64_t differ = word ^ pattern; differ != 0) {
        return v + std::countr_zero(differ) / 8;
      }
    }
  }
  while (v < n && ids[v] == id) ++v;
  return v;
}

// A colour whose pattern stands out from `c`: dark on light colours, light on dark ones.
Rgb contrast_of(Rgb c) {
  const double luma = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
  return luma > 110 ? Rgb{25, 25, 30} : Rgb{240, 240, 235};
}

}  // namespace

const options::Schema<CameraOptions>& CameraOptions::schema() {
  // The fields of view stay below 170 degrees (the model's limit).
  constexpr double kMaxFov = 170.0 * std::numbers::pi / 180.0;
  static const options::Schema<CameraOptions> schema = [] {
    options::Schema<CameraOptions> s;
    s.add("rate", &CameraOptions::rate, {1.0, 120.0}, "Hz", "Frames per second")
        .add("width", &CameraOptions::width, {16, 4096}, "px", "Image width")
        .add("height", &CameraOptions::height, {16, 4096}, "px", "Image height")
        .add("hfov", &CameraOptions::hfov, {.min = 0.1, .max = kMaxFov, .max_exclusive = true},
             "rad", "Horizontal field of view")
        .add("vfov", &CameraOptions::vfov, {.min = 0.1, .max = kMaxFov, .max_exclusive = true},
             "rad", "Vertical field of view")
        .add("depth_min", &CameraOptions::depth_min, {0.05, 5.0}, "m", "Nearest depth")
        .add("depth_max", &CameraOptions::depth_max, {0.1, 5.0}, "m",
             "Farthest depth; beyond it depth is 0 (no return)")
        .add("depth_noise_coefficient", &CameraOptions::depth_noise_coefficient, {0.0, 0.1},
             "1/m", "Depth noise sigma = this * z^2")
        .add("baseline", &CameraOptions::baseline, {0.01, 1.0}, "m",
             "Projector-camera baseline of the disparity model")
        .add("disparity_subpixels", &CameraOptions::disparity_subpixels, {0, 64}, "",
             "Disparity quantisation: 1/this pixel (0 = none)")
        .add("rgb_noise_stddev", &CameraOptions::rgb_noise_stddev, {0.0, 64.0}, "",
             "Colour noise sigma (intensity levels 0-255)")
        .add("ambient", &CameraOptions::ambient, {0.0, 1.0}, "",
             "Share of light independent of the incidence angle")
        .add("attenuation", &CameraOptions::attenuation, {0.0, 1.0}, "",
             "Brightness falls as 1 / (1 + this * depth)")
        .add("frame_id", &CameraOptions::frame_id, "Optical frame of the images");
    return s;
  }();
  return schema;
}

SimResult<void> CameraOptions::validate() const {
  if (auto e = schema().check_fields(*this)) return fail(SimError::kOption, "camera.{}", *e);
  if (!(depth_min < depth_max)) {
    return fail(SimError::kOption, "camera needs depth_min < depth_max (got {}, {})", depth_min,
                depth_max);
  }
  if (!(mount.z > 0.0)) {
    return fail(SimError::kOption, "camera.mount.z must be above the floor, got {}", mount.z);
  }
  if (frame_id.empty()) return fail(SimError::kOption, "camera.frame_id must not be empty");
  return {};
}

Camera::Camera(CameraOptions options, std::shared_ptr<const Textures> textures)
    : options_(std::move(options)),
      intrinsics_(
          PinholeCamera::from_fov(options_.width, options_.height, options_.hfov, options_.vfov)),
      textures_(std::move(textures)) {}
Camera::Camera(Camera&&) noexcept = default;
Camera& Camera::operator=(Camera&&) noexcept = default;
Camera::~Camera() = default;

SimResult<Camera> Camera::create(CameraOptions options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return Camera(std::move(options), Textures::shared());
}

Eigen::Isometry3d Camera::optical_pose(const Pose2& base_pose) const {
  const Pose2 cam = base_pose * options_.mount.planar();
  const double c = std::cos(cam.yaw), s = std::sin(cam.yaw);
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(s, -c, 0.0);      // x: right
  r.col(1) = Eigen::Vector3d(0.0, 0.0, -1.0);  // y: down
  r.col(2) = Eigen::Vector3d(c, s, 0.0);       // z: forward
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = Eigen::Vector3d(cam.x, cam.y, options_.mount.z);
  return t;
}

void Camera::render(const World& world, const Pose2& base_pose, std::uint64_t noise_key,
                    RgbdImage& out) const {
  render_impl(world, base_pose, noise_key, out, true);
}

void Camera::view_objects(const World& world, const Pose2& base_pose, RgbdImage& out) const {
  render_impl(world, base_pose, 0, out, false);
}

void Camera::render_impl(const World& world, const Pose2& base_pose, std::uint64_t noise_key,
                         RgbdImage& out, bool images) const {
  const CameraOptions& o = options_;
  const PinholeCamera& k = intrinsics_;
  const Textures& tex = *textures_;
  const int width = o.width, height = o.height;
  if (images) {
    out.rgb.create(height, width, CV_8UC3);
    out.depth.create(height, width, CV_16UC1);
  }
  out.objects.clear();

  const Pose2 cam = base_pose * o.mount.planar();
  const Eigen::Vector2d centre = cam.translation();
  const double cam_z = o.mount.z;
  const double wall_h = world.wall_height();
  const Eigen::Vector2d forward(std::cos(cam.yaw), std::sin(cam.yaw));
  const Eigen::Vector2d right(std::sin(cam.yaw), -std::cos(cam.yaw));
  const grid::GridGeometry& g = world.geometry();
  const double max_len = (g.max_corner() - g.origin).norm() + (centre - g.origin).norm() + 1.0;
  const WorldAppearance& look = world.properties().appearance;
  const auto& objects = world.objects();

  // Per row: depth and light of the floor and ceiling planes (they depend on the row only).
  std::vector<float> floor_depth(static_cast<std::size_t>(height)), ceil_depth(floor_depth);
  std::vector<float> floor_light(floor_depth), ceil_light(floor_depth), dv_over_fy(floor_depth);
  for (int v = 0; v < height; ++v) {
    const double dv = v - k.cy;
    const auto i = static_cast<std::size_t>(v);
    dv_over_fy[i] = static_cast<float>(dv / k.fy);
    floor_depth[i] = dv > 0 ? static_cast<float>(cam_z * k.fy / dv) : kInfF;
    ceil_depth[i] = dv < 0 ? static_cast<float>((wall_h - cam_z) * k.fy / -dv) : kInfF;
    floor_light[i] = static_cast<float>(0.9 / (1.0 + o.attenuation * floor_depth[i]));
    ceil_light[i] = static_cast<float>(1.0 / (1.0 + o.attenuation * ceil_depth[i]));
  }

  // Disparity (pixels) = fb / depth (metres); its noise sigma gives depth sigma
  // depth_noise_coefficient * z^2. Quantised disparity steps map to millimetres by table.
  const float dmin = static_cast<float>(o.depth_min), dmax = static_cast<float>(o.depth_max);
  const auto in_range = [&](float depth) { return depth >= dmin && depth <= dmax; };
  const float fb = static_cast<float>(k.fx * o.baseline);
  const float disparity_sigma =
      static_cast<float>(o.depth_noise_coefficient * k.fx * o.baseline) / Textures::kNoiseScale;
  const bool quantised = o.disparity_subpixels > 0;
  const float sub = static_cast<float>(o.disparity_subpixels);
  // Per row: the noise-free disparity of the floor and ceiling planes, 0 where out of range.
  std::vector<float> floor_disparity(static_cast<std::size_t>(height)),
      ceil_disparity(floor_disparity);
  for (std::size_t i = 0; i < floor_disparity.size(); ++i) {
    floor_disparity[i] = in_range(floor_depth[i]) ? fb / floor_depth[i] : 0.0f;
    ceil_disparity[i] = in_range(ceil_depth[i]) ? fb / ceil_depth[i] : 0.0f;
  }
  // Steps up to twice the disparity at depth_min (the noise reaches beyond it), 0 = no return.
  const int max_step = quantised ? static_cast<int>(2.0f * fb / dmin * sub) + 1 : 0;
  std::vector<std::uint16_t> mm_of_step(static_cast<std::size_t>(max_step) + 1, 0);
  for (int i = 1; i <= max_step; ++i) {
    const double z = 1000.0 * fb * sub / i;
    mm_of_step[static_cast<std::size_t>(i)] =
        static_cast<std::uint16_t>(std::min(z + 0.5, 65535.0));
  }
  // Noise: standard normal samples from the shared table, from offsets drawn per column.
  const std::size_t noise_span = tex.noise.size() - static_cast<std::size_t>(height);
  const float rgb_noise = static_cast<float>(o.rgb_noise_stddev) / Textures::kNoiseScale;
  const std::uint64_t key = detail::mix64(noise_key ^ 0xC0FFEE123456789ull);

  constexpr std::size_t kBlock = 8;                       // columns per shading block
  constexpr std::size_t kBlockRowBytes = 3 * kBlock + 4;  // room for store_rgb's fourth byte
  const std::size_t block_rows = images ? static_cast<std::size_t>(height) : 0;
  std::vector<std::uint8_t> block_rgb(kBlockRowBytes * block_rows);
  std::vector<std::uint16_t> block_depth(kBlock * block_rows);
  std::vector<PixelBox> boxes(objects.size());
  std::vector<ColumnObject> column_objects;
  std::vector<Surface> surfaces;
  std::vector<std::uint8_t> ids(static_cast<std::size_t>(height));
  std::vector<float> zbuf(static_cast<std::size_t>(height));
  const float wall_rgb[3] = {float(look.wall.r), float(look.wall.g), float(look.wall.b)};
  alignas(16) const float floor_rgb[4] = {float(look.floor.r), float(look.floor.g),
                                          float(look.floor.b), 0.0f};
  alignas(16) const float ceil_rgb[4] = {float(look.ceiling.r), float(look.ceiling.g),
                                         float(look.ceiling.b), 0.0f};
  alignas(16) const float no_diff[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  const auto set_colour = [](Surface& s, const float* colour, float light) {
    for (int c = 0; c < 3; ++c) s.rgb[c] = colour[c] * light;
  };
  const auto light_of = [&](double depth, double incidence) {
    return static_cast<float>((o.ambient + (1.0 - o.ambient) * std::max(incidence, 0.0)) /
                              (1.0 + o.attenuation * depth));
  };

  for (int u = 0; u < width; ++u) {
    const double a = (u - k.cx) / k.fx;
    const Eigen::Vector2d dir = forward + a * right;  // horizontal travel per metre of depth
    const double norm = std::sqrt(1.0 + a * a);
    const Eigen::Vector2d dhat = dir / norm;
    // Row at which the ray reaches elevation z at horizontal distance s.
    const auto row_at = [&](double z, double s) { return k.cy + k.fy * norm * (cam_z - z) / s; };

    column_objects.clear();
    RayHit wall = world.trace(centre, dhat, max_len, [&](int id) {
      for (const ColumnObject& c : column_objects) {
        if (c.object == id) return std::numeric_limits<double>::infinity();
      }
      if (auto hit = objects[static_cast<std::size_t>(id)].intersect(centre, dhat);
          hit && hit->enter > kNear) {
        column_objects.push_back({id, *hit});
      }
      return std::numeric_limits<double>::infinity();
    });
    const double wall_s = std::max(wall.hit() ? wall.distance : max_len, kNear);

    surfaces.clear();
    surfaces.push_back({.kind = Kind::kCeiling});
    surfaces.push_back({.kind = Kind::kFloor});
    {
      Surface s{.kind = Kind::kWall};
      s.depth = static_cast<float>(wall_s / norm);
      const float light = light_of(s.depth, -wall.normal.dot(dhat));
      set_colour(s, wall_rgb, light);
      const Eigen::Vector2d p = centre + dhat * wall_s;
      s.along = static_cast<float>(std::abs(wall.normal.x()) > 0.5 ? p.y() : p.x());
      surfaces.push_back(s);
    }
    // A depth-tested fill of the rows between two (fractional) row bounds, inclusive.
    const auto rows = [&](double top, double bottom) {
      return std::pair{std::max(0, static_cast<int>(std::ceil(top))),
                       std::min(height - 1, static_cast<int>(std::floor(bottom)))};
    };
    const auto paint_face = [&](double top, double bottom, float depth, std::uint8_t id) {
      const auto [v0, v1] = rows(top, bottom);
      for (int v = v0; v <= v1; ++v) {
        const auto vi = static_cast<std::size_t>(v);
        if (depth < zbuf[vi]) {
          zbuf[vi] = depth;
          ids[vi] = id;
        }
      }
    };
    const auto paint_plane = [&](double top, double bottom, double plane_z, std::uint8_t id) {
      const auto [v0, v1] = rows(top, bottom);
      for (int v = v0; v <= v1; ++v) {
        const auto vi = static_cast<std::size_t>(v);
        const float depth = static_cast<float>((cam_z - plane_z) / dv_over_fy[vi]);
        if (depth > 0.0f && depth < zbuf[vi]) {
          zbuf[vi] = depth;
          ids[vi] = id;
        }
      }
    };
    {
      const double top = std::clamp(row_at(wall_h, wall_s), -1.0, height + 1.0);
      const double bottom = std::clamp(row_at(0.0, wall_s), -1.0, height + 1.0);
      const int v_top = static_cast<int>(std::ceil(top));
      const int v_bottom = static_cast<int>(std::floor(bottom));
      const float wall_depth = surfaces[2].depth;
      const int a = std::clamp(v_top, 0, height), b = std::clamp(v_bottom + 1, a, height);
      std::fill(ids.begin(), ids.begin() + a, std::uint8_t{0});
      std::copy(ceil_depth.begin(), ceil_depth.begin() + a, zbuf.begin());
      std::fill(ids.begin() + a, ids.begin() + b, std::uint8_t{2});
      std::fill(zbuf.begin() + a, zbuf.begin() + b, wall_depth);
      std::fill(ids.begin() + b, ids.end(), std::uint8_t{1});
      std::copy(floor_depth.begin() + b, floor_depth.end(), zbuf.begin() + b);
    }
    // Objects in front of the wall, depth-tested per row (stacked objects come out right).
    for (const ColumnObject& c : column_objects) {
      if (c.hit.enter >= wall_s || surfaces.size() > 250) continue;
      const SimObject& obj = objects[static_cast<std::size_t>(c.object)];
      const double z0 = obj.z, z1 = std::min(obj.top(), wall_h);
      const double s_in = c.hit.enter, s_out = std::min(c.hit.exit, wall_s);
      const float colour[3] = {float(obj.colour.r), float(obj.colour.g), float(obj.colour.b)};
      if (z1 < cam_z) {  // the top is seen from above
        Surface s{.kind = Kind::kTop, .object = c.object};
        const float light = light_of(0.5 * (s_in + s_out) / norm, 1.0) * 1.08f;
        set_colour(s, colour, light);
        s.plane_z = static_cast<float>(z1);
        paint_plane(row_at(z1, s_out), row_at(z1, s_in), z1,
                    static_cast<std::uint8_t>(surfaces.size()));
        surfaces.push_back(s);
      }
      if (z0 > cam_z) {  // the bottom is seen from below
        Surface s{.kind = Kind::kBottom, .object = c.object};
        const float light = light_of(0.5 * (s_in + s_out) / norm, 1.0) * 0.6f;
        set_colour(s, colour, light);
        s.plane_z = static_cast<float>(z0);
        paint_plane(row_at(z0, s_in), row_at(z0, s_out), z0,
                    static_cast<std::uint8_t>(surfaces.size()));
        surfaces.push_back(s);
      }
      Surface s{.kind = Kind::kSide, .object = c.object};
      s.depth = static_cast<float>(s_in / norm);
      const float light = light_of(s.depth, -c.hit.normal.dot(dhat));
      set_colour(s, colour, light);
      if (obj.texture != Texture::kPlain && (obj.sides & c.hit.side) != 0) {
        const Rgb contrast = contrast_of(obj.colour);
        for (int c = 0; c < 3; ++c) {
          s.diff[c] = (c == 0 ? contrast.r : c == 1 ? contrast.g : contrast.b) * light - s.rgb[c];
        }
        s.pattern = &tex.patterns[static_cast<std::size_t>(obj.texture)];
      }
      s.along = static_cast<float>(c.hit.along);
      s.base_z = static_cast<float>(z0);
      paint_face(row_at(z1, s_in), row_at(z0, s_in), s.depth,
                 static_cast<std::uint8_t>(surfaces.size()));
      surfaces.push_back(s);
    }

    // Shade the column, one run of rows with the same surface at a time.
    const float dir_x = static_cast<float>(dir.x()), dir_y = static_cast<float>(dir.y());
    const float cx = static_cast<float>(centre.x()), cy = static_cast<float>(centre.y());
    const float cz = static_cast<float>(cam_z);
    // Columns are shaded into a block of kBlock columns that stays in the L1 cache, then copied
    // into the images row by row (writing the images column by column misses on every pixel).
    const int slot = u % static_cast<int>(kBlock);
    std::uint8_t* const rgb_col = block_rgb.data() + static_cast<std::size_t>(slot * 3);
    std::uint16_t* const depth_col = block_depth.data() + static_cast<std::size_t>(slot);
    const std::uint64_t column_bits = detail::mix64(key + static_cast<std::uint64_t>(u));
    const std::int8_t* const depth_noise =
        tex.noise.data() + (column_bits & 0xFFFFFFFFu) % noise_span;
    const std::int8_t* const colour_noise = tex.noise.data() + (column_bits >> 32) % noise_span;
    // One pixel out: depth from its noise-free disparity (0 = out of range) and its colour.
    const auto emit = [&](std::size_t vi, float disparity, const float* base, const float* diff,
                          float w, float f) {
      std::uint16_t mm = 0;
      if (disparity > 0.0f) {
        const float noisy = disparity + disparity_sigma * depth_noise[vi];
        if (quantised) {
          const int step = std::clamp(static_cast<int>(noisy * sub + 0.5f), 0, max_step);
          mm = mm_of_step[static_cast<std::size_t>(step)];
        } else if (noisy > 0.0f) {
          mm = static_cast<std::uint16_t>(std::min(1000.0f * fb / noisy + 0.5f, 65535.0f));
        }
      }
      depth_col[vi * kBlock] = mm;
      store_rgb(rgb_col + vi * kBlockRowBytes, base, diff, w, f, rgb_noise * colour_noise[vi]);
    };
    for (int v0 = 0; v0 < height;) {
      const std::uint8_t id = ids[static_cast<std::size_t>(v0)];
      const int v1 = run_end(ids.data(), v0 + 1, height, id);
      const Surface& s = surfaces[id];
      if (s.object >= 0) boxes[static_cast<std::size_t>(s.object)].add_run(u, v0, v1 - 1);
      if (!images) {  // the ground truth needs only the visible runs of each object
        v0 = v1;
        continue;
      }
      const auto first = static_cast<std::size_t>(v0), last = static_cast<std::size_t>(v1);
      switch (s.kind) {
        case Kind::kCeiling:
        case Kind::kFloor: {
          const bool floor = s.kind == Kind::kFloor;
          const TextureTile& t = floor ? tex.floor : tex.ceiling;
          const float* light = floor ? floor_light.data() : ceil_light.data();
          const float* disparity = floor ? floor_disparity.data() : ceil_disparity.data();
          const float* base = floor ? floor_rgb : ceil_rgb;
          for (std::size_t vi = first; vi < last; ++vi) {
            const float depth = zbuf[vi];
            const float f = t.at(cx + dir_x * depth, cy + dir_y * depth) * light[vi];
            emit(vi, disparity[vi], base, no_diff, 0.0f, f);
          }
          break;
        }
        case Kind::kWall: {
          const float disparity = in_range(s.depth) ? fb / s.depth : 0.0f;
          const TextureColumn column = tex.wall.column(s.along);
          for (std::size_t vi = first; vi < last; ++vi) {
            const float z = cz - dv_over_fy[vi] * s.depth;
            const float f = z < 0.08f ? 0.55f : column.at(z);
            emit(vi, disparity, s.rgb, no_diff, 0.0f, f);
          }
          break;
        }
        case Kind::kSide: {
          const float disparity = in_range(s.depth) ? fb / s.depth : 0.0f;
          if (!s.pattern) {
            for (std::size_t vi = first; vi < last; ++vi) {
              emit(vi, disparity, s.rgb, no_diff, 0.0f, 1.0f);
            }
            break;
          }
          const TextureColumn column = s.pattern->column(s.along);
          for (std::size_t vi = first; vi < last; ++vi) {
            const float z = cz - dv_over_fy[vi] * s.depth - s.base_z;
            const float w = column.at(z);
            emit(vi, disparity, s.rgb, s.diff, w, 1.0f);
          }
          break;
        }
        default:  // tops and bottoms: depth varies per row
          for (std::size_t vi = first; vi < last; ++vi) {
            const float depth = zbuf[vi];
            emit(vi, in_range(depth) ? fb / depth : 0.0f, s.rgb, no_diff, 0.0f, 1.0f);
          }
          break;
      }
      v0 = v1;
    }
    if (images && (slot == static_cast<int>(kBlock) - 1 || u == width - 1)) {
      const int first_u = u - slot;
      const auto columns = static_cast<std::size_t>(slot + 1);
      for (int v = 0; v < height; ++v) {
        const auto row = static_cast<std::size_t>(v);
        std::uint8_t* rgb_row = out.rgb.ptr<std::uint8_t>(v) + 3 * first_u;
        std::uint16_t* depth_row = out.depth.ptr<std::uint16_t>(v) + first_u;
        if (columns == kBlock) {
          std::memcpy(rgb_row, block_rgb.data() + row * kBlockRowBytes, 3 * kBlock);
          std::memcpy(depth_row, block_depth.data() + row * kBlock, sizeof(std::uint16_t) * kBlock);
        } else {
          std::memcpy(rgb_row, block_rgb.data() + row * kBlockRowBytes, 3 * columns);
          std::memcpy(depth_row, block_depth.data() + row * kBlock,
                      sizeof(std::uint16_t) * columns);
        }
      }
    }
  }

  // Ground truth of the objects seen: visible pixels against the unoccluded projection.
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const PixelBox& seen = boxes[i];
    const SimObject& obj = objects[i];
    if (seen.count == 0 || obj.object_class.empty()) continue;
    PixelBox full;
    const double z0 = obj.z, z1 = std::min(obj.top(), wall_h);
    for (int u = 0; u < width; ++u) {
      const double a = (u - k.cx) / k.fx;
      const double norm = std::sqrt(1.0 + a * a);
      const Eigen::Vector2d dhat = (forward + a * right) / norm;
      const auto hit = obj.intersect(centre, dhat);
      if (!hit || hit->enter <= kNear) continue;
      const auto row_at = [&](double z, double s) { return k.cy + k.fy * norm * (cam_z - z) / s; };
      const double top = std::min(row_at(z1, hit->enter), row_at(z1, hit->exit));
      const double bottom = std::max(row_at(z0, hit->enter), row_at(z0, hit->exit));
      const int v0 = std::max(0, static_cast<int>(std::ceil(top)));
      const int v1 = std::min(height - 1, static_cast<int>(std::floor(bottom)));
      if (v0 <= v1) full.add_run(u, v0, v1);
    }
    ObjectView view;
    view.object = static_cast<int>(i);
    view.name = obj.name;
    view.object_class = obj.object_class;
    view.bbox =
        cv::Rect(seen.umin, seen.vmin, seen.umax - seen.umin + 1, seen.vmax - seen.vmin + 1);
    if (full.count > 0) {
      view.full_bbox =
          cv::Rect(full.umin, full.vmin, full.umax - full.umin + 1, full.vmax - full.vmin + 1);
    }
    view.pixel_area = seen.count;
    view.visible_fraction =
        std::min(1.0, static_cast<double>(seen.count) / std::max(full.count, 1));
    const Eigen::Vector3d obj_centre(obj.pose.x, obj.pose.y, obj.z + 0.5 * obj.height);
    view.distance = (obj_centre - Eigen::Vector3d(centre.x(), centre.y(), cam_z)).norm();
    for (std::uint8_t bit : {side::kFront, side::kBack, side::kLeft, side::kRight}) {
      if ((obj.sides & bit) == 0) continue;
      const Eigen::Vector2d to_camera = centre - obj.side_centre(bit);
      const double len = to_camera.norm();
      if (len < 1e-9) continue;
      const double angle =
          std::acos(std::clamp(obj.side_normal(bit).dot(to_camera) / len, -1.0, 1.0));
      if (!view.viewing_angle || angle < *view.viewing_angle) {
        view.viewing_angle = angle;
        view.best_side = bit;
      }
    }
    out.objects.push_back(std::move(view));
  }
}

}  // namespace vantage::sim
