#pragma once
// Procedural textures of the renderer, generated once from fixed seeds (part of the look of the
// simulator, not of a run): power-of-two tiles sampled by metric coordinates.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace vantage::sim {

/// One column of a tile (fixed u): a strided run of texels sampled by v.
struct TextureColumn {
  const std::uint8_t* texels;  ///< the column's first texel
  int size;
  float texels_per_metre;
  float at(float v) const {
    constexpr float kOffset = 16777216.0f;
    const int j = static_cast<int>(v * texels_per_metre + kOffset) & (size - 1);
    return static_cast<float>(texels[static_cast<std::size_t>(j * size)]) * (1.0f / 128.0f);
  }
};

struct TextureTile {
  static constexpr float kUnit = 1.0f / 128.0f;  ///< value of one step of a stored texel

  int size = 0;  ///< texels per side (power of two)
  float texels_per_metre = 0;
  std::vector<std::uint8_t> texels;  ///< size * size, row-major, value = texel * kUnit

  void set(std::size_t i, float value);
  float at(float u, float v) const {
    constexpr float kOffset = 16777216.0f;  // keeps coordinates positive before truncation
    const int mask = size - 1;
    const int i = static_cast<int>(u * texels_per_metre + kOffset) & mask;
    const int j = static_cast<int>(v * texels_per_metre + kOffset) & mask;
    return static_cast<float>(texels[static_cast<std::size_t>(j * size + i)]) * kUnit;
  }
  TextureColumn column(float u) const {
    constexpr float kOffset = 16777216.0f;
    const int i = static_cast<int>(u * texels_per_metre + kOffset) & (size - 1);
    return {texels.data() + i, size, texels_per_metre};
  }
};

struct Textures {
  TextureTile wall;                     ///< brightness factor around 1 (plaster)
  TextureTile floor;                    ///< brightness factor (carpet tiles)
  TextureTile ceiling;                  ///< brightness factor (suspended ceiling panels)
  std::array<TextureTile, 5> patterns;  ///< per Texture: 0 = object colour, 1 = contrast colour
  /// Standard normal samples times kNoiseScale (int8). Image noise reads it at random offsets
  /// per column and frame: a cheap stand-in for a hash per pixel.
  static constexpr int kNoiseBits = 20;
  static constexpr float kNoiseScale = 32.0f;
  std::vector<std::int8_t> noise;

  static Textures generate();
  /// generate() once per process (the textures are fixed data from a fixed seed), shared by
  /// every camera: creating a Camera costs no texture synthesis after the first.
  static std::shared_ptr<const Textures> shared();
};

}  // namespace vantage::sim
