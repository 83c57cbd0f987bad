#pragma once
// vantage_msgs/Panorama <-> vantage::mapping::Panorama: capture window (header.stamp = first
// frame, end_stamp = last frame), pose of the panorama frame in header.frame_id, cylindrical
// projection, colour (rgb8) and depth (16UC1, cylinder distance in mm). Target
// vantage::mapping_convert.

#include <cstdint>

#include <vantage/base/result.hpp>
#include <vantage/mapping/panorama.hpp>

#include <vantage_msgs/msg/compressed_panorama.hpp>
#include <vantage_msgs/msg/panorama.hpp>

namespace vantage::convert {

enum class PanoramaMessageError {
  kBadProjection,  ///< columns, rows or top out of range, or a non-finite pose
  kBadImage,       ///< an image of the wrong encoding or size for the projection
  kBadCompression, ///< a compressed image that is not a PNG of the stated format
};

/// The message of a panorama; its images carry the panorama's stamp and frame_id.
Result<vantage_msgs::msg::Panorama, PanoramaMessageError> to_message(
    const mapping::Panorama& panorama, std::uint64_t capture_id);
/// The panorama a message carries (images copied).
Result<mapping::Panorama, PanoramaMessageError> from_message(
    const vantage_msgs::msg::Panorama& msg);

/// The panorama with its images as PNG (lossless; CompressedPanorama.idl has the formats).
/// `png_level`: zlib's 0 (fastest, largest) to 9 (slowest, smallest).
Result<vantage_msgs::msg::CompressedPanorama, PanoramaMessageError> to_compressed_message(
    const mapping::Panorama& panorama, std::uint64_t capture_id, int png_level = 1);
/// The panorama a compressed message carries, bit for bit the one compressed.
Result<mapping::Panorama, PanoramaMessageError> from_message(
    const vantage_msgs::msg::CompressedPanorama& msg);

}  // namespace vantage::convert
