#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include <vantage/grid/image_io.hpp>

#include <png.h>

namespace vantage::grid {
namespace {

// Images larger than this (pixels) are rejected before anything is allocated.
constexpr std::size_t kMaxPixels = std::size_t{1} << 30;

bool is_space(std::uint8_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// A cursor over the bytes of a PGM file.
class PgmReader {
 public:
  PgmReader(const std::vector<std::uint8_t>& bytes, std::size_t pos) : bytes_(bytes), pos_(pos) {}

  /// Skips whitespace and, when `comments`, '#' comments to the end of their line.
  void skip_space(bool comments) {
    while (pos_ < bytes_.size()) {
      if (is_space(bytes_[pos_])) {
        ++pos_;
      } else if (comments && bytes_[pos_] == '#') {
        while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && bytes_[pos_] != '\r') ++pos_;
      } else {
        break;
      }
    }
  }
  /// An unsigned decimal number, or nothing when the next byte is not a digit or the number
  /// exceeds `limit`.
  std::optional<long> number(long limit) {
    if (pos_ >= bytes_.size() || bytes_[pos_] < '0' || bytes_[pos_] > '9') return std::nullopt;
    long v = 0;
    while (pos_ < bytes_.size() && bytes_[pos_] >= '0' && bytes_[pos_] <= '9') {
      v = v * 10 + (bytes_[pos_] - '0');
      if (v > limit) return std::nullopt;
      ++pos_;
    }
    return v;
  }
  bool at_end() const { return pos_ >= bytes_.size(); }
  std::uint8_t peek() const { return bytes_[pos_]; }
  std::size_t pos() const { return pos_; }
  void advance(std::size_t n) { pos_ += n; }

 private:
  const std::vector<std::uint8_t>& bytes_;
  std::size_t pos_;
};

Result<GreyImage, ImageIoError> decode_pgm(const std::vector<std::uint8_t>& bytes,
                                           std::string_view origin) {
  const bool binary = bytes[1] == '5';
  PgmReader r(bytes, 2);
  if (r.at_end() || !(is_space(r.peek()) || r.peek() == '#')) {
    return fail(ImageIoError::kCorrupt, "{}: PGM header: no whitespace after the magic number",
                origin);
  }
  long fields[3] = {0, 0, 0};
  const char* const names[3] = {"width", "height", "maxval"};
  const long limits[3] = {1L << 20, 1L << 20, 65535};
  for (int i = 0; i < 3; ++i) {
    r.skip_space(true);
    const auto v = r.number(limits[i]);
    if (!v || *v < 1) {
      return fail(ImageIoError::kCorrupt, "{}: PGM header: the {} is missing or not in [1, {}]",
                  origin, names[i], limits[i]);
    }
    fields[i] = *v;
  }
  const int width = static_cast<int>(fields[0]);
  const int height = static_cast<int>(fields[1]);
  const long maxval = fields[2];
  const std::size_t count = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (count > kMaxPixels) {
    return fail(ImageIoError::kCorrupt, "{}: PGM of {} x {} pixels is too large", origin, width,
                height);
  }
  GreyImage image(width, height);
  const auto scale = [maxval](long v) {
    return static_cast<std::uint8_t>(maxval == 255 ? v : (v * 255 + maxval / 2) / maxval);
  };
  const auto too_large = [&](std::size_t i, long v) {
    return fail(ImageIoError::kCorrupt, "{}: pixel ({}, {}) has value {} above maxval {}", origin,
                i % static_cast<std::size_t>(width), i / static_cast<std::size_t>(width), v,
                maxval);
  };

  if (binary) {
    // Exactly one whitespace byte separates the header from the samples.
    if (r.at_end() || !is_space(r.peek())) {
      return fail(ImageIoError::kCorrupt, "{}: PGM header: no whitespace after maxval", origin);
    }
    r.advance(1);
    const std::size_t sample_bytes = maxval > 255 ? 2 : 1;
    const std::size_t available = bytes.size() - r.pos();
    if (available < count * sample_bytes) {
      return fail(ImageIoError::kCorrupt,
                  "{}: truncated PGM: {} x {} pixels need {} bytes of data, the file has {}",
                  origin, width, height, count * sample_bytes, available);
    }
    const std::uint8_t* data = bytes.data() + r.pos();
    for (std::size_t i = 0; i < count; ++i) {
      const long v = sample_bytes == 1 ? data[i] : (long{data[2 * i]} << 8) | data[2 * i + 1];
      if (v > maxval) return too_large(i, v);
      image.pixels[i] = scale(v);
    }
    return image;
  }

  for (std::size_t i = 0; i < count; ++i) {
    r.skip_space(true);
    if (r.at_end()) {
      return fail(ImageIoError::kCorrupt, "{}: truncated PGM: {} of {} pixel values present",
                  origin, i, count);
    }
    const auto v = r.number(1L << 20);
    if (!v) {
      return fail(ImageIoError::kCorrupt, "{}: PGM pixel ({}, {}) is not a number", origin,
                  i % static_cast<std::size_t>(width), i / static_cast<std::size_t>(width));
    }
    if (*v > maxval) return too_large(i, *v);
    image.pixels[i] = scale(*v);
  }
  return image;
}

// libpng reports errors through a longjmp back into the decoding function; everything with a
// destructor is owned by the caller of the function that calls setjmp, so no destructor is
// skipped.
struct PngErrorState {
  char message[200] = {};
};

[[noreturn]] void on_png_error(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof(state->message), "%s", message);
  std::longjmp(png_jmpbuf(png), 1);
}

void on_png_warning(png_structp, png_const_charp) {}

struct PngSource {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::size_t offset = 0;
};

void read_png_bytes(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (n > src->size - src->offset) png_error(png, "unexpected end of file (truncated)");
  std::memcpy(out, src->data + src->offset, n);
  src->offset += n;
}

struct PngDecodeBuffers {
  GreyImage image;
  std::vector<png_bytep> rows;
};

bool decode_png_into(const std::vector<std::uint8_t>& bytes, PngDecodeBuffers& out,
                     PngErrorState& error) {
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  if (!png) {
    std::snprintf(error.message, sizeof(error.message), "cannot create a PNG decoder");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(error.message, sizeof(error.message), "cannot create a PNG decoder");
    return false;
  }
  PngSource source{bytes.data(), bytes.size(), 0};
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &source, read_png_bytes);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info);
  const png_uint_32 height = png_get_image_height(png, info);
  const int colour = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (static_cast<std::size_t>(width) * height > kMaxPixels) png_error(png, "image too large");
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (depth == 16) png_set_strip_16(png);
  png_set_strip_alpha(png);
  if (colour & PNG_COLOR_MASK_COLOR || colour == PNG_COLOR_TYPE_PALETTE) {
    png_set_rgb_to_gray_fixed(png, 1, 29900, 58700);
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_channels(png, info) != 1 || png_get_bit_depth(png, info) != 8) {
    png_error(png, "cannot convert the image to 8-bit grey");
  }
  out.image = GreyImage(static_cast<int>(width), static_cast<int>(height));
  out.rows.resize(height);
  for (png_uint_32 y = 0; y < height; ++y) {
    out.rows[y] = out.image.pixels.data() + static_cast<std::size_t>(y) * width;
  }
  png_read_image(png, out.rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

void write_png_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

void flush_png(png_structp) {}

struct PngEncodeBuffers {
  std::vector<std::uint8_t> bytes;
  std::vector<png_bytep> rows;
};

bool encode_png_into(const GreyImage& image, PngEncodeBuffers& out, PngErrorState& error) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  if (!png) {
    std::snprintf(error.message, sizeof(error.message), "cannot create a PNG encoder");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(error.message, sizeof(error.message), "cannot create a PNG encoder");
    return false;
  }
  out.rows.resize(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) {
    // libpng takes non-const row pointers but only reads them when writing.
    out.rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(
        image.pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width));
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &out.bytes, write_png_bytes, flush_png);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, out.rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

Result<void, ImageIoError> write_file(const std::filesystem::path& path, const std::string& header,
                                      const std::uint8_t* data, std::size_t size) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return fail(ImageIoError::kWrite, "{}: cannot open for writing", path.string());
  f.write(header.data(), static_cast<std::streamsize>(header.size()));
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  f.close();
  if (!f) return fail(ImageIoError::kWrite, "{}: cannot write", path.string());
  return {};
}

Result<void, ImageIoError> check_image(const GreyImage& image, const std::filesystem::path& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() !=
          static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    return fail(ImageIoError::kWrite, "{}: cannot write an empty or inconsistent {} x {} image",
                path.string(), image.width, image.height);
  }
  return {};
}

}  // namespace

std::string_view to_string(ImageIoError code) {
  switch (code) {
    case ImageIoError::kOpen:
      return "open";
    case ImageIoError::kUnsupported:
      return "unsupported";
    case ImageIoError::kCorrupt:
      return "corrupt";
    case ImageIoError::kWrite:
      return "write";
  }
  return "unknown";
}

Result<GreyImage, ImageIoError> decode_grey_image(const std::vector<std::uint8_t>& bytes,
                                                  std::string_view origin) {
  static constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2')) {
    return decode_pgm(bytes, origin);
  }
  if (bytes.size() >= 8 &&
      std::equal(std::begin(kPngSignature), std::end(kPngSignature), bytes.begin())) {
    PngDecodeBuffers buffers;
    PngErrorState error;
    if (!decode_png_into(bytes, buffers, error)) {
      return fail(ImageIoError::kCorrupt, "{}: corrupt PNG: {}", origin, error.message);
    }
    return std::move(buffers.image);
  }
  return fail(ImageIoError::kUnsupported,
              "{}: not a PGM (P2/P5) or PNG image (the file starts with neither magic number)",
              origin);
}

Result<GreyImage, ImageIoError> read_grey_image(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail(ImageIoError::kOpen, "{}: cannot open", path.string());
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                  std::istreambuf_iterator<char>());
  if (f.bad()) return fail(ImageIoError::kOpen, "{}: cannot read", path.string());
  return decode_grey_image(bytes, path.string());
}

Result<void, ImageIoError> write_pgm(const GreyImage& image, const std::filesystem::path& path,
                                     PgmEncoding encoding, std::string_view comment) {
  if (auto ok = check_image(image, path); !ok) return ok;
  std::string header = encoding == PgmEncoding::kBinary ? "P5\n" : "P2\n";
  if (!comment.empty()) {
    header += "# ";
    for (const char c : comment) header += (c == '\n' || c == '\r') ? ' ' : c;
    header += '\n';
  }
  header += fmt::format("{} {}\n255\n", image.width, image.height);
  if (encoding == PgmEncoding::kBinary) {
    return write_file(path, header, image.pixels.data(), image.pixels.size());
  }
  std::string text;
  text.reserve(image.pixels.size() * 4);
  for (int row = 0; row < image.height; ++row) {
    // Lines of at most 70 characters, as the format asks.
    std::size_t line = 0;
    for (int x = 0; x < image.width; ++x) {
      const std::string v = std::to_string(image.at(x, row));
      if (line > 0 && line + 1 + v.size() > 70) {
        text += '\n';
        line = 0;
      } else if (line > 0) {
        text += ' ';
        ++line;
      }
      text += v;
      line += v.size();
    }
    text += '\n';
  }
  return write_file(path, header + text, nullptr, 0);
}

Result<void, ImageIoError> write_png(const GreyImage& image, const std::filesystem::path& path) {
  if (auto ok = check_image(image, path); !ok) return ok;
  PngEncodeBuffers buffers;
  PngErrorState error;
  if (!encode_png_into(image, buffers, error)) {
    return fail(ImageIoError::kWrite, "{}: cannot encode PNG: {}", path.string(), error.message);
  }
  return write_file(path, {}, buffers.bytes.data(), buffers.bytes.size());
}

}  // namespace vantage::grid
