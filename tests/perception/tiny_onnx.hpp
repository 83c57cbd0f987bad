#pragma once
// Writes a small ONNX detector that OpenCV dnn can load, for testing the dnn path without a
// downloaded model. The network sees a size x size RGB input scaled to [0, 1], max-pools it into
// cells of `cell` pixels and emits, per cell, one YOLOv5-style row
//   [cx, cy, w, h, objectness, score_red, score_green]
// in input pixels: the cell's centre, the cell's size, objectness = max red in the cell, class
// scores = max red / max green in the cell. Output "output" of shape [1, cells, 7].

#include <filesystem>

namespace vantage::perception::testing {

void write_tiny_yolo_onnx(const std::filesystem::path& path, int size, int cell);

}  // namespace vantage::perception::testing
