#pragma once
// The 80 object classes of the COCO detection benchmark, by their usual names ("tennis racket",
// "potted plant", "tv", ...), the label set of COCO-trained detectors.

#include <span>
#include <string_view>

namespace vantage::sim {

/// The 80 COCO class names in the order of the usual contiguous ids (0 = "person").
std::span<const std::string_view> coco_classes();
bool is_coco_class(std::string_view name);

}  // namespace vantage::sim
