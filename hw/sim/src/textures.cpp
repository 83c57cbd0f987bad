#include "textures.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <vantage/sim/object.hpp>

namespace vantage::sim {
namespace {

// Tileable value noise: random lattice values with `cells` cells per tile side, smoothly
// interpolated; result in [0, 1].
std::vector<float> value_noise(int size, int cells, std::mt19937_64& rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> lattice(static_cast<std::size_t>(cells * cells));
  for (float& v : lattice) v = u(rng);
  std::vector<float> out(static_cast<std::size_t>(size * size));
  const float scale = static_cast<float>(cells) / static_cast<float>(size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float fx = x * scale, fy = y * scale;
      const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
      float tx = fx - x0, ty = fy - y0;
      tx = tx * tx * (3 - 2 * tx);
      ty = ty * ty * (3 - 2 * ty);
      auto l = [&](int i, int j) {
        return lattice[static_cast<std::size_t>((j % cells) * cells + (i % cells))];
      };
      const float a = l(x0, y0) + tx * (l(x0 + 1, y0) - l(x0, y0));
      const float b = l(x0, y0 + 1) + tx * (l(x0 + 1, y0 + 1) - l(x0, y0 + 1));
      out[static_cast<std::size_t>(y * size + x)] = a + ty * (b - a);
    }
  }
  return out;
}

TextureTile tile(int size, float texels_per_metre) {
  TextureTile t;
  t.size = size;
  t.texels_per_metre = texels_per_metre;
  t.texels.assign(static_cast<std::size_t>(size * size), 0);
  return t;
}

}  // namespace

void TextureTile::set(std::size_t i, float value) {
  texels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(value / kUnit), 0L, 255L));
}

std::shared_ptr<const Textures> Textures::shared() {
  static const std::shared_ptr<const Textures> textures =
      std::make_shared<const Textures>(generate());
  return textures;
}

Textures Textures::generate() {
  Textures t;
  std::mt19937_64 rng(0x5EED7E47u);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);

  // Plaster: two octaves of soft blotches, +-7 %.
  t.wall = tile(256, 50.0f);  // 2 cm texels, 5.12 m tile
  {
    const auto coarse = value_noise(256, 8, rng);
    const auto fine = value_noise(256, 64, rng);
    for (std::size_t i = 0; i < t.wall.texels.size(); ++i) {
      t.wall.set(i, 0.93f + 0.10f * coarse[i] + 0.04f * fine[i]);
    }
  }
  // Carpet tiles of 0.64 m with dark seams, a brightness per tile and fibre noise.
  t.floor = tile(256, 50.0f);
  {
    const auto fibre = value_noise(256, 128, rng);
    std::array<float, 64> tile_shade{};
    for (float& s : tile_shade) s = 0.88f + 0.2f * u(rng);
    for (int y = 0; y < 256; ++y) {
      for (int x = 0; x < 256; ++x) {
        const int tx = x / 32, ty = y / 32;
        const bool seam = (x % 32) == 0 || (y % 32) == 0;
        const float shade = tile_shade[static_cast<std::size_t>(ty * 8 + tx)];
        t.floor.set(
            static_cast<std::size_t>(y * 256 + x),
            seam ? 0.62f : shade * (0.9f + 0.2f * fibre[static_cast<std::size_t>(y * 256 + x)]));
      }
    }
  }
  // Suspended ceiling: 0.6 m panels with grey rails.
  t.ceiling = tile(64, 1.0f / 0.05f);  // 5 cm texels, 3.2 m tile
  {
    for (int y = 0; y < 64; ++y) {
      for (int x = 0; x < 64; ++x) {
        const bool rail = (x % 12) == 0 || (y % 12) == 0;
        t.ceiling.set(static_cast<std::size_t>(y * 64 + x), rail ? 0.75f : 1.0f);
      }
    }
  }
  // Object patterns on a 1 cm grid (1.28 m tile): weight of the contrast colour.
  for (auto& p : t.patterns) p = tile(128, 100.0f);
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 128; ++x) {
      const std::size_t i = static_cast<std::size_t>(y * 128 + x);
      t.patterns[static_cast<int>(Texture::kStripes)].set(i, ((x + y) / 4) % 2 ? 0.85f : 0.0f);
      t.patterns[static_cast<int>(Texture::kChecker)].set(i, ((x / 8) + (y / 8)) % 2 ? 0.9f : 0.0f);
      const int dx = x % 8 - 4, dy = y % 8 - 4;
      t.patterns[static_cast<int>(Texture::kDots)].set(i, dx * dx + dy * dy <= 5 ? 0.9f : 0.0f);
    }
  }
  {
    const auto n = value_noise(128, 32, rng);
    auto& p = t.patterns[static_cast<int>(Texture::kNoise)];
    for (std::size_t i = 0; i < n.size(); ++i) p.set(i, std::clamp(2.0f * n[i] - 0.5f, 0.0f, 1.0f));
  }
  {
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    t.noise.resize(std::size_t{1} << kNoiseBits);
    for (std::int8_t& n : t.noise) {
      n = static_cast<std::int8_t>(std::clamp(std::lround(gauss(rng) * kNoiseScale), -127L, 127L));
    }
  }
  return t;
}

}  // namespace vantage::sim
