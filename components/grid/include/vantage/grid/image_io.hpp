#pragma once
// 8-bit grey images for map files, read and written without OpenCV (a process that loads or
// saves maps does not map OpenCV's image codecs and the libraries behind them).
//
// Reading recognises the format by its first bytes, not by the file name:
//   PGM  P5 (binary) and P2 (ASCII), maxval 1..65535; '#' comments in the header. Values are
//        scaled to 0..255 as round(v * 255 / maxval) (identity for maxval 255).
//   PNG  any bit depth and colour type, converted to 8-bit grey as OpenCV's imread(...,
//        IMREAD_GRAYSCALE) does: 16-bit samples keep their high byte, alpha is dropped,
//        palettes are expanded, colour becomes 0.299 R + 0.587 G + 0.114 B.
// Pixels are row-major with row 0 at the top of the image.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include <vantage/base/result.hpp>

namespace vantage::grid {

enum class ImageIoError {
  kOpen,         ///< the file cannot be opened or read
  kUnsupported,  ///< neither a PGM (P2/P5) nor a PNG file
  kCorrupt,      ///< a PGM or PNG file with a bad header, truncated or undecodable data
  kWrite,        ///< the output file cannot be written
};

std::string_view to_string(ImageIoError code);

struct GreyImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  ///< width * height values, row 0 at the top

  GreyImage() = default;
  GreyImage(int w, int h, std::uint8_t fill = 0)
      : width(w),
        height(h),
        pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), fill) {}

  std::uint8_t at(int x, int row) const { return pixels[index(x, row)]; }
  std::uint8_t& at(int x, int row) { return pixels[index(x, row)]; }
  bool operator==(const GreyImage&) const = default;

 private:
  std::size_t index(int x, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(x);
  }
};

/// Reads a PGM or PNG file. Errors name the file and what is wrong.
Result<GreyImage, ImageIoError> read_grey_image(const std::filesystem::path& path);
/// Decodes PGM or PNG bytes; `origin` names them in error messages.
Result<GreyImage, ImageIoError> decode_grey_image(const std::vector<std::uint8_t>& bytes,
                                                  std::string_view origin);

enum class PgmEncoding { kBinary, kAscii };  ///< P5 or P2

/// Writes a PGM with maxval 255; `comment` (one line, may be empty) goes into the header.
Result<void, ImageIoError> write_pgm(const GreyImage& image, const std::filesystem::path& path,
                                     PgmEncoding encoding = PgmEncoding::kBinary,
                                     std::string_view comment = {});
/// Writes an 8-bit grey PNG.
Result<void, ImageIoError> write_png(const GreyImage& image, const std::filesystem::path& path);

}  // namespace vantage::grid
